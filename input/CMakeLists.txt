# input/: a person's devices behind the leader (teleop_leader --input): the command shaper
# (dead-man, rate and workspace limits, hold), the device operator the loop ticks, the
# device threads (3-D mouse through libspnav, gamepad through libevdev, the dashboard's page
# through DDS) and an emulated spacenavd.
# Debian 12's libspnav-dev ships no pkg-config file.
find_path(SPNAV_INCLUDE_DIR spnav.h REQUIRED)
find_library(SPNAV_LIBRARY spnav REQUIRED)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)

add_library(teleop_input STATIC
  src/browser_reader.cpp
  src/command_shaper.cpp
  src/device_operator.cpp
  src/device_reader.cpp
  src/device_setup.cpp
  src/gamepad_mapping.cpp
  src/gamepad_reader.cpp
  src/spacemouse_reader.cpp)
add_library(teleop::input ALIAS teleop_input)
target_include_directories(teleop_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${SPNAV_INCLUDE_DIR})
target_link_libraries(teleop_input
  PUBLIC teleop::sim teleop::runtime teleop::model teleop::transport Threads::Threads
  PRIVATE ${SPNAV_LIBRARY} PkgConfig::LIBEVDEV)
teleop_warnings(teleop_input)

add_library(teleop_input_emulator STATIC emulator/spacenavd_emulator.cpp)
add_library(teleop::input_emulator ALIAS teleop_input_emulator)
target_include_directories(teleop_input_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(teleop_input_emulator PUBLIC Threads::Threads)
teleop_warnings(teleop_input_emulator)

add_executable(teleop_spacenavd_emulator emulator/teleop_spacenavd_emulator.cpp)
target_link_libraries(teleop_spacenavd_emulator PRIVATE teleop::input_emulator teleop::runtime CLI11::CLI11)
teleop_warnings(teleop_spacenavd_emulator)

include(GNUInstallDirs)
install(TARGETS teleop_spacenavd_emulator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
