# teleop_model: inspect a preset's kinematics and dynamics at a configuration.
# (Target teleop_model_tool: the name teleop_model belongs to the core/model library.)
add_executable(teleop_model_tool main.cpp)
set_target_properties(teleop_model_tool PROPERTIES OUTPUT_NAME teleop_model)
target_link_libraries(teleop_model_tool PRIVATE teleop::model CLI11::CLI11 nlohmann_json::nlohmann_json)
teleop_warnings(teleop_model_tool)
