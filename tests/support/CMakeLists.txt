# Test-only support: allocation counting for the "no heap in the real-time path" tests.
add_library(teleop_test_alloc STATIC alloc_counter.cpp)
add_library(teleop::test_alloc ALIAS teleop_test_alloc)
target_include_directories(teleop_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
teleop_warnings(teleop_test_alloc)

# Header-only helpers of integration tests (free ports, ...).
add_library(teleop_test_support INTERFACE)
add_library(teleop::test_support ALIAS teleop_test_support)
target_include_directories(teleop_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
