# Step cost of the emulated rig (valves + the scenario's PCC plant) against its 1 ms loop.
add_executable(bench_pcc_rig bench_pcc_rig.cpp)
target_link_libraries(bench_pcc_rig PRIVATE teleop::emulators)
target_compile_definitions(bench_pcc_rig PRIVATE TELEOP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
teleop_warnings(bench_pcc_rig)
