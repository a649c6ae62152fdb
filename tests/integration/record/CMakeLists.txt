# teleop_record end to end: the recorder as a process, in-process publishers of both vendors,
# the MCAP file read back with McapReader; SIGINT, SIGKILL, rotation, CSV and MAT export.
teleop_add_gtest(test_record_integration
  SOURCES test_record.cpp
  LIBS teleop::transport teleop::record nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 90)
add_dependencies(test_record_integration teleop_record_app)
target_compile_definitions(test_record_integration PRIVATE
  TELEOP_RECORD_EXE="$<TARGET_FILE:teleop_record_app>"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
pkg_check_modules(MATIO QUIET IMPORTED_TARGET matio)
if(MATIO_FOUND)
  target_link_libraries(test_record_integration PRIVATE PkgConfig::MATIO)
  target_compile_definitions(test_record_integration PRIVATE TELEOP_HAVE_MATIO=1)
endif()

# teleop_replay end to end: a recording made by teleop_record replayed to an in-process
# subscriber (window, rate, loops, filters, stamps), bad selections, and a recorded leader
# session driving a live follower (docs/record.md "Replay").
teleop_add_gtest(test_replay_integration
  SOURCES test_replay.cpp
  LIBS teleop::transport teleop::record nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 240)
teleop_flaky(TeleopReplay.RecordedLeaderSessionDrivesALiveFollowerAlongTheOriginalTrajectory
  LABELS integration
  REASON "under load the live follower misses rows of the original trajectory (187 of 190 seen)")
add_dependencies(test_replay_integration teleop_replay teleop_record_app teleop_leader teleop_follower)
target_compile_definitions(test_replay_integration PRIVATE
  TELEOP_RECORD_EXE="$<TARGET_FILE:teleop_record_app>"
  TELEOP_REPLAY_EXE="$<TARGET_FILE:teleop_replay>"
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
