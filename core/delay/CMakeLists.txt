# core/delay: delay/loss models, delay line, playout buffer, clock-offset estimation.
# Pure computation; the YAML/trace loaders run at start-up only.
add_library(teleop_delay STATIC
  src/link_model.cpp
  src/trace.cpp
  src/profile_yaml.cpp
)
add_library(teleop::delay ALIAS teleop_delay)
target_include_directories(teleop_delay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_delay PUBLIC teleop::model yaml-cpp)
teleop_warnings(teleop_delay)
