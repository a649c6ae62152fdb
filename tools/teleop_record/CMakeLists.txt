# teleop_record: records every teleop topic of one or two DDS domains into MCAP files, and
# exports a recording to CSV (and MATLAB .mat when libmatio is present).
set(_idl ${PROJECT_SOURCE_DIR}/idl/teleop.idl)
set(_idl_header ${CMAKE_CURRENT_BINARY_DIR}/gen/teleop_idl_text.hpp)
add_custom_command(
  OUTPUT ${_idl_header}
  COMMAND ${CMAKE_COMMAND} -DIDL=${_idl} -DOUT=${_idl_header} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${_idl} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "embedding teleop.idl"
  VERBATIM)

# The topic list (topics.hpp) and the embedded IDL text (teleop_idl_text.hpp), shared with
# the other tools that subscribe to every teleop topic (teleop_dashboard).
add_library(teleop_topics_catalog INTERFACE ${_idl_header})
target_include_directories(teleop_topics_catalog INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(teleop_topics_catalog INTERFACE teleop::transport)

add_executable(teleop_record_app main.cpp recorder.cpp export.cpp)
# The library of record/ is the target teleop_record; the program keeps that name on disk.
set_target_properties(teleop_record_app PROPERTIES OUTPUT_NAME teleop_record)
target_link_libraries(teleop_record_app PRIVATE teleop_topics_catalog teleop::transport teleop::record teleop::runtime
                                                CLI11::CLI11 nlohmann_json::nlohmann_json)
# MATLAB export through Debian's libmatio (pkg-config only, no CMake config): optional, the
# recorder and the CSV export work without it and `--export mat` then says why not.
pkg_check_modules(MATIO IMPORTED_TARGET matio)
if(MATIO_FOUND)
  target_link_libraries(teleop_record_app PRIVATE PkgConfig::MATIO)
  target_compile_definitions(teleop_record_app PRIVATE TELEOP_HAVE_MATIO=1)
endif()
teleop_warnings(teleop_record_app)
