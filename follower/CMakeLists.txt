add_executable(teleop_follower main.cpp)
target_link_libraries(teleop_follower PRIVATE teleop::node CLI11::CLI11)
teleop_warnings(teleop_follower)
