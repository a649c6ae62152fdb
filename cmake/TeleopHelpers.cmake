# Small helpers so every component is declared the same way.

# teleop_warnings(<target>): the project's warning set.
function(teleop_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(TELEOP_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# teleop_add_gtest(<name> SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with ctest via gtest_discover_tests.
function(teleop_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  teleop_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  include(GoogleTest)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# teleop_flaky(<test> LABELS <labels...> REASON <why>): a test known to fail under load for a
# stated reason. It keeps its labels and gains `flaky`; deploy/run-tests.sh retries only these
# (up to three runs), every other test must pass on its first run. For a test of add_test() call
# it after that; a test gtest_discover_tests creates at ctest time gets the label from an include
# file ctest reads after the discovery file, so call it after teleop_add_gtest in the same folder.
function(teleop_flaky test)
  cmake_parse_arguments(F "" "REASON" "LABELS" ${ARGN})
  if(NOT F_REASON)
    message(FATAL_ERROR "teleop_flaky(${test}): REASON is required (what fails, and under which load)")
  endif()
  list(APPEND F_LABELS flaky)
  if(TEST ${test})
    # add_test() in this folder: known now (ctest reads include files before these tests exist)
    set_tests_properties(${test} PROPERTIES LABELS "${F_LABELS}")
  else()
    string(MAKE_C_IDENTIFIER "${test}" _id)
    set(_file ${CMAKE_CURRENT_BINARY_DIR}/flaky_${_id}.cmake)
    file(WRITE ${_file} "# ${F_REASON}\nset_tests_properties(\"${test}\" PROPERTIES LABELS \"${F_LABELS}\")\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_file})
  endif()
  set_property(GLOBAL APPEND PROPERTY TELEOP_FLAKY_TESTS "${test}: ${F_REASON}")
endfunction()

# teleop_libfuzzer_tests(<suite> <name> <fuzzer binary> <seed corpus dir> <seconds>)
# The two tests of a libFuzzer binary: <suite>.<name>.ReplaysCorpus runs the committed
# seeds once; <suite>.<name>.ShortRun fuzzes for <seconds>. New inputs go to the build
# tree, so the committed seeds stay read only.
function(teleop_libfuzzer_tests suite name exe corpus seconds)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  file(MAKE_DIRECTORY ${_work})
  add_test(NAME ${suite}.${name}.ReplaysCorpus COMMAND ${exe} -runs=0 ${corpus})
  add_test(NAME ${suite}.${name}.ShortRun
    COMMAND ${exe} -max_total_time=${seconds} -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 ${_work} ${corpus})
  set_tests_properties(${suite}.${name}.ReplaysCorpus PROPERTIES LABELS fuzz TIMEOUT 60)
  set_tests_properties(${suite}.${name}.ShortRun PROPERTIES LABELS fuzz TIMEOUT 120)
endfunction()
