# Hardware emulators for the follower bridge: the pneumatic unit on a pty (running the
# firmware's own board logic) driving the scenario's PCC plant (or a first-order stand-in),
# and a NatNet (OptiTrack) server.
add_library(teleop_emulators
  src/pty_board.cpp
  src/pneumatic_valves.cpp
  src/pneumatic_plant.cpp
  src/pcc_rig.cpp
  src/rig_geometry.cpp
  src/natnet_writer.cpp
  src/natnet_commands.cpp
  src/natnet_server.cpp
  src/fault_schedule.cpp
)
add_library(teleop::emulators ALIAS teleop_emulators)
target_include_directories(teleop_emulators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_emulators PUBLIC teleop_bridge_board teleop_bridge teleop::sim
  PRIVATE util Threads::Threads)
teleop_warnings(teleop_emulators)

add_executable(teleop_pneumatic_emulator apps/pneumatic_emulator_main.cpp)
target_link_libraries(teleop_pneumatic_emulator PRIVATE teleop::emulators teleop::runtime CLI11::CLI11)
teleop_warnings(teleop_pneumatic_emulator)

add_executable(teleop_natnet_emulator apps/natnet_emulator_main.cpp)
target_link_libraries(teleop_natnet_emulator PRIVATE teleop::emulators CLI11::CLI11)
teleop_warnings(teleop_natnet_emulator)
