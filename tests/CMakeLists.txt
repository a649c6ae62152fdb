add_subdirectory(support)

# Test suites, one folder per component in each kind:
#   unit/<c>/         GoogleTest, fast, one process
#   integration/<c>/  real processes, DDS, namespaces, ptys
#   fuzz/<c>/         fuzz targets (a short run is a test)
#   bench/<c>/        benchmark programs: print figures, never run by ctest
foreach(kind unit integration fuzz bench)
  file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  list(SORT _dirs)
  foreach(dir IN LISTS _dirs)
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
      if(kind STREQUAL "bench" AND NOT TELEOP_BUILD_BENCH)
        continue()
      endif()
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()

# Tests labelled `flaky` (teleop_flaky) are the only ones deploy/run-tests.sh retries.
get_property(_flaky GLOBAL PROPERTY TELEOP_FLAKY_TESTS)
list(LENGTH _flaky _n_flaky)
message(STATUS "tests labelled flaky (retried up to 3 runs): ${_n_flaky}")
foreach(t IN LISTS _flaky)
  message(STATUS "  ${t}")
endforeach()

# Layout: every C/C++ file in git matches .clang-format (clang-format 14, Debian 12).
find_program(TELEOP_CLANG_FORMAT clang-format)
if(TELEOP_CLANG_FORMAT AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME Style.EverySourceFileMatchesClangFormat
    COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/lint.sh --format)
  set_tests_properties(Style.EverySourceFileMatchesClangFormat PROPERTIES LABELS unit TIMEOUT 300)
endif()
# Size: no function in non-test code above 120 lines, except those deploy/function_size_allow.txt
# still lists (the list only shrinks; docs/development.md "Function size").
find_program(TELEOP_PYTHON3 python3)
if(TELEOP_PYTHON3 AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME Style.NoFunctionAbove120LinesBeyondTheAllowList
    COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/lint.sh --function-size)
  set_tests_properties(Style.NoFunctionAbove120LinesBeyondTheAllowList PROPERTIES LABELS unit TIMEOUT 120)
endif()
