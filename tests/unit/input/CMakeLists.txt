teleop_add_gtest(test_input
  SOURCES test_command_shaper.cpp test_gamepad_mapping.cpp test_device_setup.cpp test_device_operator.cpp
          test_browser_input.cpp
  LIBS teleop::input teleop::test_alloc)
target_compile_definitions(test_input PRIVATE TELEOP_INPUT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
