# Multi-process and socket tests of the follower bridge against its emulators.

teleop_add_gtest(test_bridge_natnet_client SOURCES test_natnet_client.cpp
  LIBS teleop::bridge teleop::emulators teleop::test_support LABELS integration TIMEOUT 60)

teleop_add_gtest(test_bridge_rig_emulator SOURCES test_rig_emulator.cpp
  LIBS teleop::bridge teleop::emulators teleop::test_support LABELS integration TIMEOUT 90)
target_compile_definitions(test_bridge_rig_emulator PRIVATE
  TELEOP_PNEUMATIC_EMULATOR="$<TARGET_FILE:teleop_pneumatic_emulator>"
  TELEOP_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
add_dependencies(test_bridge_rig_emulator teleop_pneumatic_emulator)

# The calibration workflow through the command-line tools: emulator step responses ->
# teleop_calibrate -> a calibration file the loader accepts.
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/calibration_workflow)
add_test(NAME BridgeCalibrationWorkflow.EmulatorWritesStepResponses
  COMMAND teleop_pneumatic_emulator --step-response-csv ${_dir}/steps.csv --segments 3)
add_test(NAME BridgeCalibrationWorkflow.CalibrateFitsAndWritesYaml
  COMMAND teleop_calibrate ${_dir}/steps.csv -o ${_dir}/calibration.yaml)
add_test(NAME BridgeCalibrationWorkflow.CalibrateRejectsMalformedCsv
  COMMAND teleop_calibrate ${CMAKE_CURRENT_SOURCE_DIR}/malformed_steps.csv -o ${_dir}/never.yaml)
set_tests_properties(BridgeCalibrationWorkflow.EmulatorWritesStepResponses PROPERTIES
  FIXTURES_SETUP bridge_steps LABELS integration)
set_tests_properties(BridgeCalibrationWorkflow.CalibrateFitsAndWritesYaml PROPERTIES
  FIXTURES_REQUIRED bridge_steps PASS_REGULAR_EXPRESSION "wrote .*calibration.yaml" LABELS integration)
set_tests_properties(BridgeCalibrationWorkflow.CalibrateRejectsMalformedCsv PROPERTIES
  WILL_FAIL TRUE LABELS integration)
file(MAKE_DIRECTORY ${_dir})

teleop_add_gtest(test_bridge_natnet_emulator_process SOURCES test_natnet_emulator_process.cpp
  LIBS teleop::bridge teleop::test_support LABELS integration TIMEOUT 60)
target_compile_definitions(test_bridge_natnet_emulator_process PRIVATE
  TELEOP_NATNET_EMULATOR="$<TARGET_FILE:teleop_natnet_emulator>")
add_dependencies(test_bridge_natnet_emulator_process teleop_natnet_emulator)

teleop_add_gtest(test_bridge_natnet_commands_process SOURCES test_natnet_commands_process.cpp
  LIBS teleop::bridge LABELS integration TIMEOUT 90)
target_compile_definitions(test_bridge_natnet_commands_process PRIVATE
  TELEOP_NATNET_EMULATOR="$<TARGET_FILE:teleop_natnet_emulator>"
  TELEOP_PNEUMATIC_EMULATOR="$<TARGET_FILE:teleop_pneumatic_emulator>")
add_dependencies(test_bridge_natnet_commands_process teleop_natnet_emulator teleop_pneumatic_emulator)
