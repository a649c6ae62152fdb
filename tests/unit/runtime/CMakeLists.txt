teleop_add_gtest(test_runtime SOURCES test_latest_slot.cpp test_periodic_loop.cpp test_shutdown.cpp test_shm_hygiene.cpp
  LIBS teleop::runtime teleop::test_alloc)
