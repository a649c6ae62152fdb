# sim/: plants, operator, environment, delay lines, the scenario runner and teleop_sim.
add_library(teleop_sim STATIC
  src/actuator.cpp
  src/sensor_fault.cpp
  src/continuous_reference.cpp
  src/delay_line.cpp
  src/environment.cpp
  src/evaluation.cpp
  src/log_writer.cpp
  src/model_factory.cpp
  src/monitor_checks.cpp
  src/monitor_plots.cpp
  src/monitor_wiring.cpp
  src/operator.cpp
  src/plant.cpp
  src/plots.cpp
  src/runner.cpp
  src/simulated_arm.cpp
  src/scenario.cpp
  src/summary.cpp
)
add_library(teleop::sim ALIAS teleop_sim)
target_include_directories(teleop_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_sim PUBLIC teleop::control teleop::model teleop::monitor teleop::delay yaml-cpp nlohmann_json::nlohmann_json)
teleop_warnings(teleop_sim)

add_executable(teleop_sim_app app/teleop_sim.cpp)
set_target_properties(teleop_sim_app PROPERTIES OUTPUT_NAME teleop_sim)
target_link_libraries(teleop_sim_app PRIVATE teleop::sim CLI11::CLI11)
teleop_warnings(teleop_sim_app)

# The monitors' labelled evaluation (docs/monitor.md, "Evaluation"): not part of the test suite.
add_executable(teleop_monitor_eval app/teleop_monitor_eval.cpp)
target_link_libraries(teleop_monitor_eval PRIVATE teleop::sim CLI11::CLI11 Threads::Threads)
target_compile_definitions(teleop_monitor_eval PRIVATE
  TELEOP_EVAL_SUITE="${CMAKE_CURRENT_SOURCE_DIR}/scenarios/evaluation/monitor_suite.yaml")
teleop_warnings(teleop_monitor_eval)

