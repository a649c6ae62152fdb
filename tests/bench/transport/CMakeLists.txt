# Benchmarks (programs, never ctest): bench_reader_path here; ping_overhead.sh runs teleop_ping.
add_executable(bench_transport_reader_path bench_reader_path.cpp)
target_link_libraries(bench_transport_reader_path PRIVATE teleop::transport CLI11::CLI11)
teleop_warnings(bench_transport_reader_path)
