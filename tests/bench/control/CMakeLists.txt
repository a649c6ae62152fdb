# Benchmark (never run by ctest): realtime factor of the reference scenarios and the
# cost of one control step. Prints figures and one JSON line.
add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE teleop::sim)
target_compile_definitions(bench_control PRIVATE TELEOP_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/sim/scenarios")
teleop_warnings(bench_control)
