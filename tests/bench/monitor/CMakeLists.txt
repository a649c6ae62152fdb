add_executable(bench_monitor bench_monitor.cpp)
target_link_libraries(bench_monitor PRIVATE teleop::monitor teleop::delay CLI11::CLI11)
teleop_warnings(bench_monitor)
