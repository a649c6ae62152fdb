add_executable(bench_bridge bench_bridge.cpp)
target_link_libraries(bench_bridge PRIVATE teleop::bridge teleop::bridge_board teleop::emulators CLI11::CLI11)
teleop_warnings(bench_bridge)
