# record/: MCAP writer and reader (the log format of Foxglove, Lichtblick and rosbag2),
# our own code over Debian's libzstd and liblz4 (no MCAP library is packaged).
add_library(teleop_record STATIC
  src/crc32.cpp src/compression.cpp src/record_codec.cpp src/mcap_writer.cpp
  src/byte_source.cpp src/chunk_loader.cpp src/summary_loader.cpp src/linear_scan.cpp
  src/message_cursor.cpp src/mcap_reader.cpp)
add_library(teleop::record ALIAS teleop_record)
target_include_directories(teleop_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(teleop_record PRIVATE TELEOP_RECORD_VERSION="${PROJECT_VERSION}")
target_link_libraries(teleop_record PRIVATE zstd::libzstd_shared PkgConfig::LZ4)
teleop_warnings(teleop_record)
