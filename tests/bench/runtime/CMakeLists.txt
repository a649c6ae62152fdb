add_executable(bench_loop_jitter bench_loop_jitter.cpp)
target_link_libraries(bench_loop_jitter PRIVATE teleop::runtime CLI11::CLI11)
teleop_warnings(bench_loop_jitter)
