add_executable(teleop_leader main.cpp)
target_link_libraries(teleop_leader PRIVATE teleop::node CLI11::CLI11)
teleop_warnings(teleop_leader)
