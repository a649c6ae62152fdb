# runtime: what the node loops need from the OS (absolute-deadline periodic loop,
# real-time set-up, signal-driven shutdown, lock-free hand-off). No DDS, no core math.
add_library(teleop_runtime STATIC
  src/periodic_loop.cpp
  src/loop_stats.cpp
  src/realtime.cpp
  src/shutdown.cpp
  src/shm_hygiene.cpp)
add_library(teleop::runtime ALIAS teleop_runtime)
target_include_directories(teleop_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_runtime PUBLIC Threads::Threads)
teleop_warnings(teleop_runtime)
