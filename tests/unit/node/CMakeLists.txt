file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
teleop_add_gtest(test_node_unit
  SOURCES test_compat.cpp test_gate.cpp test_stream.cpp test_emulator_profile.cpp test_session_clock.cpp
    test_simulated_robot.cpp
  LIBS teleop::node teleop::delay_emulator)
teleop_add_gtest(test_node_supervision
  SOURCES test_supervision.cpp test_playout.cpp
  LIBS teleop::node teleop::test_alloc)
target_compile_definitions(test_node_supervision PRIVATE TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_definitions(test_node_unit PRIVATE
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# The run stage (TickLoop) against a fake peer link: no DDS, no processes.
teleop_add_gtest(test_node_tick_loop
  SOURCES test_tick_loop.cpp
  LIBS teleop::node teleop::test_alloc)
target_compile_definitions(test_node_tick_loop PRIVATE TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
