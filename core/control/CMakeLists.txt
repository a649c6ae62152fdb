# core/control: RTSBT / ATSBT task-space laws, robust terms, null-space sub-tasks.
# Pure computation on top of core/model; step() never allocates and never throws.
add_library(teleop_control STATIC
  src/subtasks.cpp
  src/implicit_step.cpp
  src/task_space_law.cpp
  src/torque_limits.cpp
)
add_library(teleop::control ALIAS teleop_control)
target_include_directories(teleop_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_control PUBLIC teleop::model)
teleop_warnings(teleop_control)
