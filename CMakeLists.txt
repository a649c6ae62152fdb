# teleop: bilateral teleoperation of soft robots over DDS (RTSBT).
cmake_minimum_required(VERSION 3.25)
project(teleop VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TELEOP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TELEOP_BUILD_BENCH "Build the benchmark programs" ON)
option(TELEOP_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TeleopHelpers)

# Every dependency is a Debian package (deploy/install-deps.sh installs them all).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(CycloneDDS REQUIRED)
# Chunk compression for record/ (MCAP): Debian 12 ships a CMake config for zstd but
# only a pkg-config file for lz4.
find_package(zstd REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
if(TELEOP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()

# Layers, in dependency order (see README "Architecture"). A component is added
# once its folder has a CMakeLists.txt, so the tree builds at every step.
set(TELEOP_COMPONENTS
  idl
  core/model
  core/control
  core/delay
  core/monitor
  runtime
  transport
  record
  sim
  bridge
  emulators
  input
  node
  leader
  follower
  delay_emulator
  tools
)
foreach(component IN LISTS TELEOP_COMPONENTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

if(TELEOP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Installation (used by the container image): every user-facing executable that exists,
# the scenarios and the deployment profiles.
include(GNUInstallDirs)
set(TELEOP_EXECUTABLES
  teleop_leader teleop_follower teleop_delay_app teleop_sim_app teleop_ping teleop_model_tool
  teleop_calibrate teleop_pneumatic_emulator teleop_natnet_emulator teleop_clock teleop_record_app teleop_replay)
foreach(exe IN LISTS TELEOP_EXECUTABLES)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
foreach(dir sim/scenarios deploy/profiles deploy/qos deploy/dds)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/teleop/${dir})
  endif()
endforeach()
