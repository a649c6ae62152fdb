# Benchmark (never run by ctest): the simulator's realtime factor on the reference scenarios,
# median of N runs, with the machine's load average. Prints figures and one JSON line.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE teleop::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(bench_sim PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")
teleop_warnings(bench_sim)

# Report (never run by ctest): explicit vs implicit vs continuous-time reference per scenario,
# and the sensitivity to starts perturbed by 1e-9 (docs/control.md, "Discrete time").
add_executable(report_discretization report_discretization.cpp)
target_link_libraries(report_discretization PRIVATE teleop::sim CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(report_discretization PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")
teleop_warnings(report_discretization)
