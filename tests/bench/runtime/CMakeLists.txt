add_executable(bench_loop_jitter bench_loop_jitter.cpp)
target_link_libraries(bench_loop_jitter PRIVATE teleop::runtime CLI11::CLI11)
teleop_warnings(bench_loop_jitter)

# How often the hypervisor takes a vCPU away (spinners per CPU, gaps counted).
add_executable(bench_host_stalls bench_host_stalls.cpp)
target_link_libraries(bench_host_stalls PRIVATE CLI11::CLI11 Threads::Threads)
teleop_warnings(bench_host_stalls)
