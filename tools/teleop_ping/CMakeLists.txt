add_executable(teleop_ping main.cpp ping_stats.cpp)
target_link_libraries(teleop_ping PRIVATE teleop::transport CLI11::CLI11 nlohmann_json::nlohmann_json)
teleop_warnings(teleop_ping)
