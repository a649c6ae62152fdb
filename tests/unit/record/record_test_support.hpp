// Shared by the record tests: scratch paths, whole-file reads, and reading every
// message back into plain values so tests compare what went in with what came out.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "teleop/record/mcap_reader.hpp"
#include "teleop/record/mcap_writer.hpp"

namespace teleop::record::test {

// A path in the build tree named after the running test.
inline std::string scratch_path(const std::string& suffix = ".mcap") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  return std::string(TELEOP_RECORD_TEST_DIR) + "/" + name + suffix;
}

inline std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Tests use small chunks to get many of them.
inline WriterOptions small_chunks(std::uint64_t chunk_bytes, Compression c = Compression::kZstd) {
  WriterOptions opt;
  opt.compression = c;
  opt.chunk_size_bytes = chunk_bytes;
  return opt;
}

// A message's bytes that differ by index and length, so a mix-up shows.
inline std::vector<std::uint8_t> payload(std::uint32_t i) {
  std::vector<std::uint8_t> p(8 + i % 57);
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<std::uint8_t>(i * 31 + k * 7);
  return p;
}

// "none", "zstd", "lz4": names for tests parameterised on the compression.
inline std::string compression_param_name(const ::testing::TestParamInfo<Compression>& p) {
  const auto name = compression_name(p.param);
  return name.empty() ? std::string("none") : std::string(name);
}

struct ReadMessage {
  std::string topic;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::vector<std::uint8_t> data;
  bool operator==(const ReadMessage&) const = default;
};

inline void PrintTo(const ReadMessage& m, std::ostream* os) {
  *os << "{" << m.topic << " seq " << m.sequence << " log " << m.log_time << " pub " << m.publish_time << ", "
      << m.data.size() << " bytes}";
}

struct ReadBack {
  std::vector<ReadMessage> messages;
  Status status;
};

inline ReadBack read_all(const McapReader& reader, const MessageFilter& filter = {}) {
  ReadBack out;
  MessageCursor cursor = reader.messages(filter);
  MessageView m;
  while (cursor.next(m))
    out.messages.push_back(
        {m.channel->topic, m.sequence, m.log_time_ns, m.publish_time_ns, {m.data.begin(), m.data.end()}});
  out.status = cursor.status();
  return out;
}

}  // namespace teleop::record::test

namespace teleop::record {
inline void PrintTo(Compression c, std::ostream* os) { *os << test::compression_param_name({c, 0}); }
}  // namespace teleop::record
