# core/monitor: storage functions V_1/V_2 (4.11, 4.17), dissipation/bound/precondition
# checks, lambda scheduler, time-domain passivity observer/controller, node supervisor.
# Pure computation, no I/O; step functions never allocate.
add_library(teleop_monitor STATIC
  src/supervisor.cpp
  src/supervisor_actions.cpp
  src/names.cpp
  src/config_yaml.cpp
)
add_library(teleop::monitor ALIAS teleop_monitor)
target_include_directories(teleop_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_monitor PUBLIC teleop::model teleop::delay)
teleop_warnings(teleop_monitor)
