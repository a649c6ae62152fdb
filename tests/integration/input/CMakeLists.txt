# A 3-D mouse through the real libspnav against the emulated spacenavd (its AF_UNIX protocol),
# driving the simulated leader arm; and teleop_leader --input spacemouse as a process.
teleop_add_gtest(test_input_spacemouse
  SOURCES test_spacemouse_emulated.cpp
  LIBS teleop::input teleop::input_emulator teleop::node
  LABELS integration
  TIMEOUT 120)
target_compile_definitions(test_input_spacemouse PRIVATE
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

teleop_add_gtest(test_input_leader
  SOURCES test_leader_input.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 120)
add_dependencies(test_input_leader teleop_leader teleop_follower teleop_spacenavd_emulator)
target_compile_definitions(test_input_leader PRIVATE
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_SPNAVD_EMULATOR_EXE="$<TARGET_FILE:teleop_spacenavd_emulator>"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
