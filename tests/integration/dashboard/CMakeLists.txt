# teleop_dashboard end to end: the server as a process, in-process publishers of both vendors,
# a Boost.Beast client for the page, Chart.js, the frames and the Foxglove WebSocket protocol.
if(NOT TARGET teleop_dashboard)
  return()
endif()
find_package(Boost 1.70 REQUIRED)
teleop_add_gtest(test_dashboard_integration
  SOURCES test_dashboard.cpp beast_client.cpp
  LIBS teleop::transport Boost::boost nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 90)
add_dependencies(test_dashboard_integration teleop_dashboard)
target_compile_definitions(test_dashboard_integration PRIVATE
  TELEOP_DASHBOARD_EXE="$<TARGET_FILE:teleop_dashboard>"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  BOOST_ASIO_NO_DEPRECATED)
# The page's script under node with stub charts, when node is installed (Debian nodejs).
find_program(TELEOP_NODE_EXE NAMES node nodejs)
if(TELEOP_NODE_EXE)
  target_compile_definitions(test_dashboard_integration PRIVATE
    TELEOP_NODE_EXE="${TELEOP_NODE_EXE}" TELEOP_PAGE_CHECK_JS="${CMAKE_CURRENT_SOURCE_DIR}/page_check.js")
endif()

# teleop_dashboard --allow-input driving teleop_leader --input browser (processes), and the refusals.
teleop_add_gtest(test_dashboard_input
  SOURCES test_dashboard_input.cpp beast_client.cpp
  LIBS teleop::transport Boost::boost nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 120)
teleop_flaky(TeleopDashboardInput.OneClientAtATimeOnlyTheCommandTopicAndWhatIsTakenReachesDds
  LABELS integration
  REASON "once (2026-12-21, the suite beside a fuzz campaign on 2 cores) a WebSocket read ended in end of file after 60 s; passed in the runs before; not diagnosed")
add_dependencies(test_dashboard_input teleop_dashboard teleop_leader teleop_follower)
target_compile_definitions(test_dashboard_input PRIVATE
  TELEOP_DASHBOARD_EXE="$<TARGET_FILE:teleop_dashboard>"
  TELEOP_LEADER_EXE="$<TARGET_FILE:teleop_leader>"
  TELEOP_FOLLOWER_EXE="$<TARGET_FILE:teleop_follower>"
  TELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  BOOST_ASIO_NO_DEPRECATED)
if(TELEOP_NODE_EXE)
  target_compile_definitions(test_dashboard_input PRIVATE
    TELEOP_NODE_EXE="${TELEOP_NODE_EXE}" TELEOP_PAGE_INPUT_CHECK_JS="${CMAKE_CURRENT_SOURCE_DIR}/page_input_check.js")
endif()

# The page in a real headless browser (Debian's chromium, installed by deploy/install-deps.sh
# from deploy/packages/dashboard.txt), driven over the DevTools protocol.
find_program(TELEOP_CHROMIUM_EXE NAMES chromium chromium-browser)
if(TELEOP_CHROMIUM_EXE)
  teleop_add_gtest(test_dashboard_browser
    SOURCES test_dashboard_browser.cpp beast_client.cpp
    LIBS teleop::transport Boost::boost nlohmann_json::nlohmann_json
    LABELS integration
    TIMEOUT 120)
  add_dependencies(test_dashboard_browser teleop_dashboard)
  target_compile_definitions(test_dashboard_browser PRIVATE
    TELEOP_DASHBOARD_EXE="$<TARGET_FILE:teleop_dashboard>"
    TELEOP_CHROMIUM_EXE="${TELEOP_CHROMIUM_EXE}"
    TELEOP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    BOOST_ASIO_NO_DEPRECATED)
else()
  message(WARNING "chromium not found: the dashboard's browser test is not built (deploy/install-deps.sh installs it)")
endif()
