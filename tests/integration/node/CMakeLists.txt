# Node integration tests: real processes (leader, follower, teleop_delay, teleop_sim, a test publisher).
add_executable(node_test_inject inject.cpp)
target_link_libraries(node_test_inject PRIVATE teleop::node teleop::transport teleop::runtime CLI11::CLI11)
teleop_warnings(node_test_inject)

teleop_add_gtest(test_node_integration
  SOURCES test_nodes.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 110)
add_dependencies(test_node_integration teleop_leader teleop_follower teleop_delay_app teleop_sim_app node_test_inject)
target_compile_definitions(test_node_integration PRIVATE
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_DELAY_EXE="$<TARGET_FILE:teleop_delay_app>"
  TELEOP_SIM_EXE="$<TARGET_FILE:teleop_sim_app>"
  TELEOP_INJECT_EXE="$<TARGET_FILE:node_test_inject>"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

# The nodes' monitors and supervisor (docs/nodes.md "Monitors and supervisor").
teleop_add_gtest(test_node_monitors
  SOURCES test_node_monitors.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 120)
add_dependencies(test_node_monitors teleop_leader teleop_follower teleop_delay_app)
target_compile_definitions(test_node_monitors PRIVATE
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_DELAY_EXE="$<TARGET_FILE:teleop_delay_app>"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
