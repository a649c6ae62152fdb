teleop_add_gtest(test_transport_unit
  SOURCES test_qos_profile.cpp test_validation.cpp test_queues.cpp test_type_names.cpp test_reader_arrival.cpp
  LIBS teleop::transport yaml-cpp
  TIMEOUT 60)
target_compile_definitions(test_transport_unit PRIVATE TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
