add_executable(teleop_calibrate main.cpp)
target_link_libraries(teleop_calibrate PRIVATE teleop::bridge CLI11::CLI11)
teleop_warnings(teleop_calibrate)
