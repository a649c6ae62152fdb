teleop_add_gtest(test_monitor
  SOURCES test_windowed_integral.cpp test_storage.cpp test_checks.cpp test_lambda_scheduler.cpp
          test_passivity.cpp test_supervisor.cpp test_monitor_alloc.cpp test_config_yaml.cpp test_denominators.cpp
          test_chatter.cpp test_frozen.cpp
  LIBS teleop::monitor teleop::test_alloc)
