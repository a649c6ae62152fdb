# The fuzz campaign (docs/fuzz.md): one libFuzzer target per parser, run for a stated number
# of executions by deploy/launch/fuzz-campaign.sh, never by the default test suite.
#
# Active only with -DTELEOP_FUZZ_CAMPAIGN=ON and clang. The campaign build configures the
# whole project with clang and the instrumentation flags (the script does it):
#   CC=clang CXX=clang++ cmake -G Ninja -S . -B build-fuzz -DTELEOP_FUZZ_CAMPAIGN=ON \
#     -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
#     -DCMAKE_CXX_FLAGS="<the same>" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g"
# so the libraries under test are instrumented (coverage, ASan, UBSan, asserts on); the targets
# link with -fsanitize=fuzzer. tests/CMakeLists.txt adds this folder like every tests/fuzz/*
# folder; in any other build (gcc, or the option off) it returns at once and adds nothing.
option(TELEOP_FUZZ_CAMPAIGN "Build the libFuzzer campaign targets (tests/fuzz/campaign; clang only)" OFF)
if(NOT TELEOP_FUZZ_CAMPAIGN)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(WARNING "TELEOP_FUZZ_CAMPAIGN needs clang (CC=clang CXX=clang++): the campaign targets are not built")
  return()
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "TELEOP_FUZZ_CAMPAIGN: CMAKE_CXX_FLAGS lacks -fsanitize=fuzzer-no-link,address,undefined; the "
                  "libraries under test are not instrumented (only the target sources are). "
                  "deploy/launch/fuzz-campaign.sh configures the build as it should be.")
endif()

set(_here ${CMAKE_CURRENT_SOURCE_DIR})
add_custom_target(fuzz_campaign)

# campaign_fuzz(<name> LIBS ... [SOURCE_DIR])
function(campaign_fuzz name)
  cmake_parse_arguments(F "SOURCE_DIR" "" "LIBS;INCLUDES" ${ARGN})
  add_executable(${name} ${_here}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS} yaml-cpp)
  target_include_directories(${name} PRIVATE ${_here} ${F_INCLUDES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                                         -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  if(F_SOURCE_DIR)
    target_compile_definitions(${name} PRIVATE TELEOP_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  # The committed seeds (and regress-* inputs of fixed findings) must still pass: a replay.
  if(TELEOP_BUILD_TESTS)
    add_test(NAME CampaignFuzz.${name}.ReplaysCorpus COMMAND ${name} -runs=0 ${_here}/corpus/${name})
    set_tests_properties(CampaignFuzz.${name}.ReplaysCorpus PROPERTIES LABELS fuzz_campaign TIMEOUT 120)
  endif()
  add_dependencies(fuzz_campaign ${name})
endfunction()

campaign_fuzz(fuzz_scenario_yaml LIBS teleop::sim SOURCE_DIR)
campaign_fuzz(fuzz_qos_yaml LIBS teleop::transport)
campaign_fuzz(fuzz_link_profile_yaml LIBS teleop::delay_emulator teleop::delay SOURCE_DIR)
campaign_fuzz(fuzz_monitor_yaml LIBS teleop::monitor)
campaign_fuzz(fuzz_delay_trace LIBS teleop::delay)
campaign_fuzz(fuzz_calibration_yaml LIBS teleop::bridge)
campaign_fuzz(fuzz_rig_yaml LIBS teleop::bridge SOURCE_DIR)
campaign_fuzz(fuzz_natnet_modeldef LIBS teleop::bridge)
# The backend's private pieces (from_wire, the generated Fast DDS types) are what a received
# sample goes through, so this target reaches into transport/src.
campaign_fuzz(fuzz_sample_validation LIBS teleop::node teleop::transport teleop::idl_fastdds fastrtps fastcdr
              INCLUDES ${PROJECT_SOURCE_DIR}/transport/src)
campaign_fuzz(fuzz_cli_overrides LIBS teleop::node teleop::sim CLI11::CLI11 SOURCE_DIR)

# `fuzz_campaign` builds everything the campaign runs: the targets above and the three
# short-run targets of tests/fuzz/bridge and tests/fuzz/record (built there by clang custom
# commands; tests/fuzz/record is added after this folder, hence the deferred call).
function(_campaign_add_existing)
  foreach(t fuzz_bridge_deframer_build fuzz_bridge_natnet_build fuzz_mcap_reader_build)
    if(TARGET ${t})
      add_dependencies(fuzz_campaign ${t})
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL _campaign_add_existing)
