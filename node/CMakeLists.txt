# node/: what teleop_leader and teleop_follower share: session compatibility, inbound stream
# checks, the safety gate (hold / resync), robot ports (simulated arm and plant), the loop.
add_library(teleop_node STATIC
  src/clock_sync.cpp
  src/compat.cpp
  src/configure.cpp
  src/gate.cpp
  src/handshake.cpp
  src/hardware_port.cpp
  src/node_summary.cpp
  src/options.cpp
  src/peer_link.cpp
  src/playout.cpp
  src/recorder.cpp
  src/robot_port.cpp
  src/session.cpp
  src/stream.cpp
  src/supervision.cpp
  src/tick_loop.cpp)
add_library(teleop::node ALIAS teleop_node)
target_include_directories(teleop_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_node
  PUBLIC teleop::sim teleop::input teleop::transport teleop::runtime teleop::delay teleop::bridge
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
teleop_warnings(teleop_node)
# --plant hardware without --hardware-config: the emulated rig's config in this source tree.
target_compile_definitions(teleop_node PRIVATE
  TELEOP_DEFAULT_HARDWARE_CONFIG="${CMAKE_SOURCE_DIR}/bridge/config/rig_emulated.yaml")
