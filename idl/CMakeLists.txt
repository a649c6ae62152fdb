# Wire types: idl/teleop.idl generated at build time by fastddsgen and idlc into separate
# directories (both name their header teleop.h), giving one library per vendor.
# Only transport/ links these libraries.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
find_program(IDLC_EXECUTABLE idlc REQUIRED)

set(TELEOP_IDL ${CMAKE_CURRENT_SOURCE_DIR}/teleop.idl)
set(_fast_dir ${CMAKE_CURRENT_BINARY_DIR}/gen_fastdds/teleop_idl_fastdds)
set(_cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/gen_cyclonedds/teleop_idl_cyclonedds)

set(_fast_out ${_fast_dir}/teleop.h ${_fast_dir}/teleop.cxx
              ${_fast_dir}/teleopPubSubTypes.h ${_fast_dir}/teleopPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${_fast_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fast_dir}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${_fast_dir} ${TELEOP_IDL} > /dev/null
  DEPENDS ${TELEOP_IDL}
  COMMENT "fastddsgen teleop.idl"
  VERBATIM)

set(_cyc_out ${_cyc_dir}/teleop.h ${_cyc_dir}/teleop.c)
add_custom_command(
  OUTPUT ${_cyc_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_cyc_dir}
  COMMAND ${IDLC_EXECUTABLE} -o ${_cyc_dir} ${TELEOP_IDL}
  DEPENDS ${TELEOP_IDL}
  COMMENT "idlc teleop.idl"
  VERBATIM)

# Include as <teleop_idl_fastdds/teleop.h> / <teleop_idl_cyclonedds/teleop.h>: no clash.
add_library(teleop_idl_fastdds STATIC ${_fast_out})
target_include_directories(teleop_idl_fastdds PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen_fastdds
                                              PRIVATE ${_fast_dir})
target_link_libraries(teleop_idl_fastdds PUBLIC fastrtps fastcdr)
set_target_properties(teleop_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(teleop::idl_fastdds ALIAS teleop_idl_fastdds)

add_library(teleop_idl_cyclonedds STATIC ${_cyc_out})
target_include_directories(teleop_idl_cyclonedds PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen_cyclonedds
                                                 PRIVATE ${_cyc_dir})
target_link_libraries(teleop_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
set_target_properties(teleop_idl_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(teleop::idl_cyclonedds ALIAS teleop_idl_cyclonedds)
