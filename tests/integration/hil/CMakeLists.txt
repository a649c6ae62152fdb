# Hardware-in-the-loop: teleop_follower --plant hardware against both emulators (pty board +
# NatNet), driven by teleop_leader over DDS, compared with the same session on --plant sim.
teleop_add_gtest(test_hil_follower
  SOURCES test_hil.cpp
  LIBS nlohmann_json::nlohmann_json teleop::test_support
  LABELS integration
  TIMEOUT 90)
target_include_directories(test_hil_follower PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/node)  # proc.hpp
add_dependencies(test_hil_follower teleop_leader teleop_follower teleop_pneumatic_emulator)
target_compile_definitions(test_hil_follower PRIVATE
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_PNEUMATIC_EMULATOR="$<TARGET_FILE:teleop_pneumatic_emulator>"
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

# The hardware RobotPort's RT methods allocate nothing (in-process, against the emulator).
teleop_add_gtest(test_hil_hardware_port
  SOURCES test_hardware_port_alloc.cpp
  LIBS teleop::node teleop::test_alloc
  LABELS integration
  TIMEOUT 60)
target_include_directories(test_hil_hardware_port PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/node)
add_dependencies(test_hil_hardware_port teleop_pneumatic_emulator)
target_compile_definitions(test_hil_hardware_port PRIVATE
  TELEOP_PNEUMATIC_EMULATOR="$<TARGET_FILE:teleop_pneumatic_emulator>"
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

# The hardware path under faults (docs/faults.md, "The hardware path"): one short session per
# teleop_pneumatic_emulator --fault, the follower's outcome and time to safe state asserted.
teleop_add_gtest(test_hil_faults
  SOURCES test_hil_faults.cpp
  LIBS nlohmann_json::nlohmann_json teleop::test_support
  LABELS integration
  TIMEOUT 90)
target_include_directories(test_hil_faults PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration/node)  # proc.hpp
add_dependencies(test_hil_faults teleop_leader teleop_follower teleop_pneumatic_emulator)
target_compile_definitions(test_hil_faults PRIVATE
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_PNEUMATIC_EMULATOR="$<TARGET_FILE:teleop_pneumatic_emulator>"
  TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
