# teleop_dashboard: a live view of a session (web page + Foxglove WebSocket protocol) over
# Boost.Beast (Debian libboost-dev, header-only); Chart.js comes from Debian's libjs-chart.js at
# run time.
find_package(Boost 1.70 REQUIRED)

set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_web_header ${CMAKE_CURRENT_BINARY_DIR}/gen/teleop_dashboard_web.hpp)
add_custom_command(
  OUTPUT ${_web_header}
  COMMAND ${CMAKE_COMMAND} -DHTML=${_web}/index.html -DJS=${_web}/dashboard.js -DINPUT_JS=${_web}/input.js
          -DOUT=${_web_header} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${_web}/index.html ${_web}/dashboard.js ${_web}/input.js ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "embedding the dashboard page"
  VERBATIM)

add_executable(teleop_dashboard main.cpp capture.cpp client_publish.cpp command_link.cpp foxglove.cpp live_view.cpp server.cpp
  ${_web_header})
target_include_directories(teleop_dashboard PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(teleop_dashboard PRIVATE teleop_topics_catalog teleop::transport teleop::runtime Boost::boost
                                               CLI11::CLI11 nlohmann_json::nlohmann_json)
# Beast without Boost.System's separate library (header-only since 1.69).
target_compile_definitions(teleop_dashboard PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
teleop_warnings(teleop_dashboard)
include(GNUInstallDirs)
install(TARGETS teleop_dashboard RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
