# The dissertation's claims on the shipped scenario files (sim/scenarios), in-process.
teleop_add_gtest(test_sim_scenarios
  SOURCES test_scenarios.cpp
  LIBS teleop::sim
  LABELS integration
  TIMEOUT 300)
target_compile_definitions(test_sim_scenarios PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios"
                                                      TELEOP_SIM_EXE="$<TARGET_FILE:teleop_sim_app>")
add_dependencies(test_sim_scenarios teleop_sim_app)

# The monitors wired into the simulator (docs/monitoring_in_sim.md).
teleop_add_gtest(test_sim_monitor_wiring
  SOURCES test_monitor_wiring.cpp
  LIBS teleop::sim
  LABELS integration
  TIMEOUT 120)
target_compile_definitions(test_sim_monitor_wiring PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")

# The monitors' labelled evaluation on a small suite (the full one: teleop_monitor_eval).
teleop_add_gtest(test_sim_monitor_eval
  SOURCES test_monitor_eval.cpp
  LIBS teleop::sim
  LABELS integration
  TIMEOUT 300)
target_compile_definitions(test_sim_monitor_eval PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")
