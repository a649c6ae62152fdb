teleop_add_gtest(test_delay
  SOURCES test_link_model.cpp test_delay_line.cpp test_trace_and_profile.cpp test_playout_buffer.cpp test_clock_offset.cpp
  LIBS teleop::delay teleop::test_alloc)
target_compile_definitions(test_delay PRIVATE TELEOP_DELAY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
