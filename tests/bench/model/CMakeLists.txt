# Benchmark program (not a test): median full-evaluation time per preset.
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE teleop::model)
teleop_warnings(bench_model)
