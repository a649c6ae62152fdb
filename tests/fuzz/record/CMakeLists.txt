# Fuzzing the MCAP reader (tests/fuzz/record). As for the bridge targets: with clang, a
# libFuzzer binary (ASan + UBSan) built by a custom command from the record sources, so
# the rest of the project keeps its compiler, with a corpus replay and a short
# time-boxed run as tests; without clang, the target linked to the bridge's replay
# driver so the corpus still runs.
set(_record ${PROJECT_SOURCE_DIR}/record)
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(TELEOP_RECORD_FUZZ_SECONDS 20 CACHE STRING "libFuzzer -max_total_time for the MCAP reader fuzz target (seconds)")
option(TELEOP_FUZZ_WITH_LIBFUZZER "Build the fuzz targets with clang's libFuzzer when clang is found" ON)
find_program(TELEOP_CLANGXX clang++)

# The seeds are made by our own writer: cmake --build <dir> --target record_fuzz_make_corpus,
# then run it on tests/fuzz/record/corpus and commit the files.
add_executable(record_fuzz_make_corpus EXCLUDE_FROM_ALL make_corpus.cpp)
target_link_libraries(record_fuzz_make_corpus PRIVATE teleop::record)
teleop_warnings(record_fuzz_make_corpus)

get_target_property(_record_sources teleop_record SOURCES)
list(TRANSFORM _record_sources PREPEND ${_record}/)
set(_target fuzz_mcap_reader)
set(_source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_mcap_reader.cpp)
if(TELEOP_FUZZ_WITH_LIBFUZZER AND TELEOP_CLANGXX)
  file(GLOB _record_headers ${_record}/include/teleop/record/*.hpp ${_record}/src/*.hpp)
  set(_exe ${CMAKE_CURRENT_BINARY_DIR}/${_target})
  add_custom_command(OUTPUT ${_exe}
    COMMAND ${TELEOP_CLANGXX} -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -std=c++20
            -I${_record}/include -DTELEOP_RECORD_VERSION="${PROJECT_VERSION}"
            ${_source} ${_record_sources} -lzstd -llz4 -o ${_exe}
    DEPENDS ${_source} ${_record_sources} ${_record_headers}
    COMMENT "clang libFuzzer: ${_target}" VERBATIM)
  add_custom_target(${_target}_build ALL DEPENDS ${_exe})
  teleop_libfuzzer_tests(RecordFuzz ${_target} ${_exe} ${_corpus} ${TELEOP_RECORD_FUZZ_SECONDS})
else()
  add_executable(${_target} ${_source} ${PROJECT_SOURCE_DIR}/tests/fuzz/bridge/replay_main.cpp)
  target_link_libraries(${_target} PRIVATE teleop::record)
  add_test(NAME RecordFuzz.${_target}.ReplaysCorpus COMMAND ${_target} ${_corpus})
  set_tests_properties(RecordFuzz.${_target}.ReplaysCorpus PROPERTIES LABELS fuzz TIMEOUT 60)
endif()
