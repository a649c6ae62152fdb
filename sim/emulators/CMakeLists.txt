# Hardware emulators for the follower bridge: the pneumatic unit on a pty (running the
# firmware's own board logic) with a soft-plant stand-in, and a NatNet (OptiTrack) server.
add_library(teleop_sim_emulators
  src/pty_board.cpp
  src/pneumatic_plant.cpp
  src/rig_geometry.cpp
  src/natnet_writer.cpp
  src/natnet_server.cpp
)
add_library(teleop::sim_emulators ALIAS teleop_sim_emulators)
target_include_directories(teleop_sim_emulators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_sim_emulators PUBLIC teleop_bridge_board teleop_bridge
  PRIVATE util Threads::Threads)
teleop_warnings(teleop_sim_emulators)
