teleop_add_gtest(test_sim
  SOURCES test_scenario_parse.cpp test_sim_parts.cpp test_runner_planar.cpp test_real_models.cpp test_log_writer.cpp
  LIBS teleop::sim teleop::test_alloc)
target_include_directories(test_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../control)
