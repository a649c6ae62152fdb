# The transport layer: the only code that includes DDS headers. One vendor-neutral interface
# (include/teleop/transport), two backends (src/fastdds, src/cyclonedds), the QoS profile parser.
add_library(teleop_transport STATIC
  src/common.cpp
  src/validation.cpp
  src/qos.cpp
  src/raw_ping.cpp
  src/raw_capture.cpp
  src/fastdds/fastdds_common.cpp
  src/fastdds/fastdds_backend.cpp
  src/fastdds/fastdds_raw_ping.cpp
  src/fastdds/fastdds_capture.cpp
  src/cyclonedds/cyclonedds_common.cpp
  src/cyclonedds/cyclonedds_backend.cpp
  src/cyclonedds/cyclonedds_raw_ping.cpp
  src/cyclonedds/cyclonedds_capture.cpp)
add_library(teleop::transport ALIAS teleop_transport)
target_include_directories(teleop_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The vendors and generated types stay private: nothing above transport/ sees a DDS header.
target_link_libraries(teleop_transport
  PUBLIC Threads::Threads
  PRIVATE teleop::idl_fastdds teleop::idl_cyclonedds fastrtps fastcdr CycloneDDS::ddsc yaml-cpp)
teleop_warnings(teleop_transport)
