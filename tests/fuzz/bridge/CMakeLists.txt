# Fuzzing the serial deframer (+ the firmware's board logic) and the NatNet parser.
# With clang: libFuzzer binaries (ASan + UBSan), built by custom commands so the rest of the
# project keeps its compiler; a short time-boxed run and a corpus replay are tests.
# Without clang: the same targets linked to a replay driver, so the corpus still runs.
set(_src ${PROJECT_SOURCE_DIR}/bridge)
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(_proto_c ${_src}/protocol/tpu_protocol.c ${_src}/protocol/tpu_cobs.c ${_src}/protocol/tpu_crc16.c)
set(_includes -I${_src}/include -I${_src}/protocol -I${_src}/firmware)
set(TELEOP_FUZZ_SECONDS 20 CACHE STRING "libFuzzer -max_total_time per bridge fuzz target (seconds)")

option(TELEOP_FUZZ_WITH_LIBFUZZER "Build the bridge fuzz targets with clang's libFuzzer when clang is found" ON)
find_program(TELEOP_CLANG clang)
find_program(TELEOP_CLANGXX clang++)

# bridge_fuzz(<name> C_SOURCES ... CXX_SOURCES ... CORPUS <dir>)
function(bridge_fuzz name)
  cmake_parse_arguments(F "" "CORPUS" "C_SOURCES;CXX_SOURCES" ${ARGN})
  if(TELEOP_FUZZ_WITH_LIBFUZZER AND TELEOP_CLANG AND TELEOP_CLANGXX)
    set(_flags -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined)
    set(_objs "")
    foreach(c IN LISTS F_C_SOURCES)
      get_filename_component(_base ${c} NAME_WE)
      set(_o ${CMAKE_CURRENT_BINARY_DIR}/${name}_${_base}.o)
      add_custom_command(OUTPUT ${_o}
        COMMAND ${TELEOP_CLANG} ${_flags} -fsanitize=fuzzer-no-link -std=c99 ${_includes} -c ${c} -o ${_o}
        DEPENDS ${c} IMPLICIT_DEPENDS C ${c} VERBATIM)
      list(APPEND _objs ${_o})
    endforeach()
    set(_exe ${CMAKE_CURRENT_BINARY_DIR}/${name})
    add_custom_command(OUTPUT ${_exe}
      COMMAND ${TELEOP_CLANGXX} ${_flags} -fsanitize=fuzzer -std=c++20 ${_includes} ${F_CXX_SOURCES} ${_objs} -o ${_exe}
      DEPENDS ${F_CXX_SOURCES} ${_objs} ${_src}/include/teleop/bridge/protocol.hpp
              ${_src}/include/teleop/bridge/natnet_parser.hpp ${_src}/include/teleop/bridge/natnet_types.hpp
              ${_src}/firmware/board.h ${_src}/protocol/tpu_protocol.h
      COMMENT "clang libFuzzer: ${name}" VERBATIM)
    add_custom_target(${name}_build ALL DEPENDS ${_exe})
    teleop_libfuzzer_tests(BridgeFuzz ${name} ${_exe} ${F_CORPUS} ${TELEOP_FUZZ_SECONDS})
  else()
    add_executable(${name} ${F_CXX_SOURCES} ${F_C_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    target_include_directories(${name} PRIVATE ${_src}/include ${_src}/protocol ${_src}/firmware)
    add_test(NAME BridgeFuzz.${name}.ReplaysCorpus COMMAND ${name} ${F_CORPUS})
  endif()
  set_tests_properties(BridgeFuzz.${name}.ReplaysCorpus PROPERTIES LABELS fuzz TIMEOUT 60)
endfunction()

bridge_fuzz(fuzz_bridge_deframer
  C_SOURCES ${_proto_c} ${_src}/firmware/board.c
  CXX_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_deframer.cpp
  CORPUS ${_corpus}/deframer)
bridge_fuzz(fuzz_bridge_natnet
  CXX_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_natnet.cpp ${_src}/src/natnet_parser.cpp
  CORPUS ${_corpus}/natnet)
