// What a McapReader knows about its file once open() is done, whichever way it got
// there (summary or scan); the message cursor reads only this and the byte source.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "byte_source.hpp"
#include "teleop/record/mcap_reader.hpp"

namespace teleop::record::detail {

// A Message record outside any chunk (allowed by the spec; our writer makes none).
struct LooseMessage {
  std::uint64_t offset = 0;  // of the record
  std::uint64_t length = 0;  // of the record, prefix included
  std::uint64_t log_time = 0;
};

struct Contents {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunks;
  std::vector<LooseMessage> loose;
  std::uint64_t data_end_offset = 0;  // of the Data End record; 0 when none was found
};

// Fills `out` from the footer and summary. A failure is the reason to scan instead.
Status load_summary(ByteSource& src, std::uint64_t data_start, Contents& out);
// Fills `out` by walking the records from `data_start`, recovering what it can.
void scan_records(ByteSource& src, std::uint64_t data_start, const ReaderOptions& opt, Contents& out,
                  ReadReport& report);
// Checks the Data End record's CRC against bytes [0, data_end_offset).
Status verify_data_section(ByteSource& src, std::uint64_t data_end_offset);

}  // namespace teleop::record::detail

namespace teleop::record {

struct McapReader::State {
  std::unique_ptr<detail::ByteSource> src;
  ReaderOptions options;
  Header header;
  detail::Contents contents;
  ReadReport report;
};

}  // namespace teleop::record
