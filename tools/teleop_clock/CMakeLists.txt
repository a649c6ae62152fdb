add_executable(teleop_clock main.cpp)
target_link_libraries(teleop_clock PRIVATE teleop::transport teleop::delay CLI11::CLI11 nlohmann_json::nlohmann_json)
teleop_warnings(teleop_clock)
