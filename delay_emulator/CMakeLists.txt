# delay_emulator/: teleop_delay, the DDS relay that injects the link behaviour of a profile.
add_library(teleop_delay_emulator STATIC src/profile.cpp)
add_library(teleop::delay_emulator ALIAS teleop_delay_emulator)
target_include_directories(teleop_delay_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_delay_emulator PUBLIC teleop::delay teleop::transport yaml-cpp)
teleop_warnings(teleop_delay_emulator)

add_executable(teleop_delay_app src/main.cpp)
set_target_properties(teleop_delay_app PROPERTIES OUTPUT_NAME teleop_delay)
target_link_libraries(teleop_delay_app PRIVATE teleop::delay_emulator teleop::runtime CLI11::CLI11 nlohmann_json::nlohmann_json)
teleop_warnings(teleop_delay_app)
