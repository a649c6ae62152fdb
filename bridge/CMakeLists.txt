# Follower hardware bridge: pneumatic unit (serial), torque->PWM maps, NatNet client,
# configuration estimation. The protocol codec is C99 and shared with the firmware.

add_library(teleop_bridge_protocol STATIC
  protocol/tpu_crc16.c
  protocol/tpu_cobs.c
  protocol/tpu_protocol.c)
add_library(teleop::bridge_protocol ALIAS teleop_bridge_protocol)
target_include_directories(teleop_bridge_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/protocol)
set_target_properties(teleop_bridge_protocol PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_compile_options(teleop_bridge_protocol PRIVATE -Wall -Wextra -Wpedantic)

# The firmware's hardware-independent core (board logic), built for the host so the
# unit tests and the pneumatic-unit emulator run the very code flashed to the board.
add_library(teleop_bridge_board STATIC firmware/board.c)
add_library(teleop::bridge_board ALIAS teleop_bridge_board)
target_include_directories(teleop_bridge_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/firmware)
target_link_libraries(teleop_bridge_board PUBLIC teleop_bridge_protocol)
set_target_properties(teleop_bridge_board PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_compile_options(teleop_bridge_board PRIVATE -Wall -Wextra -Wpedantic)

add_library(teleop_bridge
  src/serial_port.cpp
  src/pneumatic_link.cpp
  src/torque_map.cpp
  src/calibration_fit.cpp
  src/natnet_version.cpp
  src/natnet_parser.cpp
  src/natnet_modeldef.cpp
  src/natnet_client.cpp
  src/configuration_estimator.cpp
  src/valve_check.cpp
  src/hardware_plant.cpp
)
add_library(teleop::bridge ALIAS teleop_bridge)
target_include_directories(teleop_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_bridge PUBLIC teleop_bridge_protocol teleop::model Eigen3::Eigen yaml-cpp
  PRIVATE Threads::Threads teleop::delay)  # teleop::delay: yaml_fields.hpp (unknown-field errors)
teleop_warnings(teleop_bridge)

add_subdirectory(firmware)
