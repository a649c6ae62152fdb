teleop_add_gtest(test_record
  SOURCES test_round_trip.cpp test_recovery.cpp test_corruption.cpp test_spec_layout.cpp
  LIBS teleop::record
  TIMEOUT 300)
# Scratch files go to the build tree.
target_compile_definitions(test_record PRIVATE TELEOP_RECORD_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# teleop_replay's timeline, seq continuation and stdin commands (header-only parts of the tool).
teleop_add_gtest(test_replay_timeline
  SOURCES test_replay_timeline.cpp
  LIBS teleop::record teleop::transport)
target_include_directories(test_replay_timeline PRIVATE ${PROJECT_SOURCE_DIR}/tools/teleop_replay)
