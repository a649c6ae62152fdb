teleop_add_gtest(test_control
  SOURCES test_robust_terms.cpp test_task_space_law.cpp test_subtasks.cpp test_closed_loop.cpp test_implicit_step.cpp
  LIBS teleop::control teleop::test_alloc)
target_include_directories(test_control PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
