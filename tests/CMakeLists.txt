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
