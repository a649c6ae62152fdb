# Benchmark (never run by ctest): the simulator's realtime factor on the reference scenarios,
# median of N runs, with the machine's load average. Prints figures and one JSON line.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE teleop::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(bench_sim PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")
teleop_warnings(bench_sim)
