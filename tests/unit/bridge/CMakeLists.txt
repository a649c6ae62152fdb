teleop_add_gtest(test_bridge_protocol SOURCES test_protocol.cpp LIBS teleop::bridge)
target_include_directories(test_bridge_protocol PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

teleop_add_gtest(test_bridge_board SOURCES test_board.cpp LIBS teleop::bridge teleop::bridge_board)
target_include_directories(test_bridge_board PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The firmware's protocol sources as strict C99 on the host, against the shared vectors.
add_executable(test_bridge_vectors_c99 tpu_vectors_c99.c
  ${PROJECT_SOURCE_DIR}/bridge/protocol/tpu_protocol.c
  ${PROJECT_SOURCE_DIR}/bridge/protocol/tpu_cobs.c
  ${PROJECT_SOURCE_DIR}/bridge/protocol/tpu_crc16.c)
target_include_directories(test_bridge_vectors_c99 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/bridge/protocol)
set_target_properties(test_bridge_vectors_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(test_bridge_vectors_c99 PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME BridgeProtocol.C99VectorsMatch COMMAND test_bridge_vectors_c99)
set_tests_properties(BridgeProtocol.C99VectorsMatch PROPERTIES LABELS unit TIMEOUT 30)

if(TARGET teleop_pneumatic_firmware)
  add_test(NAME BridgeFirmware.HexBuiltAndFitsAtmega2560
    COMMAND ${CMAKE_COMMAND} -DHEX=${TELEOP_FIRMWARE_HEX} -DELF=${TELEOP_FIRMWARE_ELF}
            -DAVR_SIZE=${TELEOP_AVR_SIZE_EXE} -P ${PROJECT_SOURCE_DIR}/bridge/firmware/check_firmware.cmake)
  set_tests_properties(BridgeFirmware.HexBuiltAndFitsAtmega2560 PROPERTIES LABELS unit TIMEOUT 30)
endif()

teleop_add_gtest(test_bridge_pneumatic_link SOURCES test_pneumatic_link.cpp
  LIBS teleop::bridge teleop::emulators TIMEOUT 60)
teleop_add_gtest(test_bridge_natnet SOURCES test_natnet.cpp LIBS teleop::bridge teleop::emulators)
target_include_directories(test_bridge_natnet PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
teleop_add_gtest(test_bridge_natnet_modeldef SOURCES test_natnet_modeldef.cpp LIBS teleop::bridge teleop::emulators)
target_include_directories(test_bridge_natnet_modeldef PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
teleop_add_gtest(test_bridge_estimation SOURCES test_estimation.cpp test_velocity_noise.cpp LIBS teleop::bridge teleop::emulators)
teleop_add_gtest(test_bridge_torque_map SOURCES test_torque_map.cpp LIBS teleop::bridge)
teleop_add_gtest(test_bridge_calibration_fit SOURCES test_calibration_fit.cpp LIBS teleop::bridge teleop::emulators)
teleop_add_gtest(test_bridge_hardware_config SOURCES test_hardware_config.cpp LIBS teleop::bridge)
target_compile_definitions(test_bridge_hardware_config PRIVATE TELEOP_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
teleop_add_gtest(test_bridge_realtime_alloc SOURCES test_realtime_alloc.cpp
  LIBS teleop::bridge teleop::emulators teleop::test_alloc)
target_include_directories(test_bridge_realtime_alloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The host's side of the hardware-path faults (docs/faults.md): stuck valve, marker swap, NatNet version change.
teleop_add_gtest(test_bridge_rig_faults SOURCES test_rig_faults.cpp LIBS teleop::bridge teleop::emulators)
