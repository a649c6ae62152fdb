# teleop_replay: publishes a teleop_record recording (MCAP) back onto DDS with its timing.
add_executable(teleop_replay main.cpp replay.cpp)
target_link_libraries(teleop_replay PRIVATE teleop::transport teleop::record teleop::runtime
                                            CLI11::CLI11 nlohmann_json::nlohmann_json)
teleop_warnings(teleop_replay)
