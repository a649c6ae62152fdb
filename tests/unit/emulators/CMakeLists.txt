# The emulated rig's actuation and plant: pneumatic valves and the PCC rig (emulators).
teleop_add_gtest(test_emulators_rig
  SOURCES test_pcc_rig.cpp
  LIBS teleop::emulators teleop::test_alloc
  TIMEOUT 60)
target_compile_definitions(test_emulators_rig PRIVATE TELEOP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")

# The pneumatic emulator's fault injection (--fault): parser, schedule, serial bit flipper.
teleop_add_gtest(test_emulators_faults
  SOURCES test_fault_schedule.cpp
  LIBS teleop::emulators teleop::test_alloc
  TIMEOUT 30)
