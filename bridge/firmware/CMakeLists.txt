# Firmware for the Arduino Mega (ATmega2560), built with Debian's gcc-avr/avr-libc when
# avr-gcc is on the PATH. Same protocol sources as the host library.
find_program(TELEOP_AVR_GCC avr-gcc)
find_program(TELEOP_AVR_OBJCOPY avr-objcopy)
find_program(TELEOP_AVR_SIZE avr-size)
if(NOT TELEOP_AVR_GCC OR NOT TELEOP_AVR_OBJCOPY)
  message(STATUS "bridge/firmware: avr-gcc not found, firmware not built")
  return()
endif()

set(_proto ${CMAKE_CURRENT_SOURCE_DIR}/../protocol)
set(_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/main_avr.c
  ${CMAKE_CURRENT_SOURCE_DIR}/board.c
  ${_proto}/tpu_protocol.c
  ${_proto}/tpu_cobs.c
  ${_proto}/tpu_crc16.c)
set(_headers
  ${CMAKE_CURRENT_SOURCE_DIR}/board.h
  ${_proto}/tpu_protocol.h
  ${_proto}/tpu_cobs.h
  ${_proto}/tpu_crc16.h)
set(_elf ${CMAKE_CURRENT_BINARY_DIR}/teleop_pneumatic_fw.elf)
set(_hex ${CMAKE_CURRENT_BINARY_DIR}/teleop_pneumatic_fw.hex)

add_custom_command(OUTPUT ${_elf}
  COMMAND ${TELEOP_AVR_GCC} -mmcu=atmega2560 -DF_CPU=16000000UL -std=c99 -Os -Wall -Wextra
          -ffunction-sections -fdata-sections -Wl,--gc-sections
          -I${CMAKE_CURRENT_SOURCE_DIR} -I${_proto} ${_sources} -o ${_elf}
  DEPENDS ${_sources} ${_headers}
  COMMENT "avr-gcc: pneumatic-unit firmware"
  VERBATIM)
add_custom_command(OUTPUT ${_hex}
  COMMAND ${TELEOP_AVR_OBJCOPY} -O ihex -R .eeprom ${_elf} ${_hex}
  DEPENDS ${_elf}
  VERBATIM)
add_custom_target(teleop_pneumatic_firmware ALL DEPENDS ${_hex})

set(TELEOP_FIRMWARE_ELF ${_elf} CACHE INTERNAL "pneumatic-unit firmware ELF")
set(TELEOP_FIRMWARE_HEX ${_hex} CACHE INTERNAL "pneumatic-unit firmware Intel HEX")
set(TELEOP_AVR_SIZE_EXE "${TELEOP_AVR_SIZE}" CACHE INTERNAL "avr-size")

# Flashing (not part of the build): cmake --build <dir> --target flash_pneumatic_firmware
# -DTELEOP_AVR_PORT=/dev/ttyACM0. Needs avrdude (apt install avrdude), not installed by default.
find_program(TELEOP_AVRDUDE avrdude)
set(TELEOP_AVR_PORT /dev/ttyACM0 CACHE STRING "serial port of the Arduino Mega for flashing")
if(TELEOP_AVRDUDE)
  add_custom_target(flash_pneumatic_firmware
    COMMAND ${TELEOP_AVRDUDE} -p atmega2560 -c wiring -P ${TELEOP_AVR_PORT} -b 115200 -D -U flash:w:${_hex}:i
    DEPENDS ${_hex} VERBATIM)
endif()
