// Damaged files: every CRC the format has is checked, malformed lengths give an error
// naming the byte, and no single flipped byte makes the reader crash.
#include <algorithm>

#include "record_test_support.hpp"

namespace teleop::record {
namespace {

std::vector<std::uint8_t> sample(Compression c, std::uint32_t n = 90, std::uint64_t chunk = 600) {
  const std::string path = test::scratch_path();
  McapWriter w;
  EXPECT_TRUE(w.open(path, test::small_chunks(chunk, c)).ok);
  const auto ch = w.add_channel("/a", w.add_schema("S", std::string("struct S { long x; };")).value).value;
  for (std::uint32_t i = 0; i < n; ++i) EXPECT_TRUE(w.write(ch, i, 10 * i, 10 * i, test::payload(i)).ok);
  EXPECT_TRUE(w.close().ok);
  return test::file_bytes(path);
}

std::vector<ChunkIndex> chunks_of(const std::vector<std::uint8_t>& bytes) {
  McapReader r;
  EXPECT_TRUE(r.open_memory(bytes).ok);
  return r.chunk_indexes();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(McapCorruption, ChunkCrcMismatchEndsIndexedIterationNamingTheChunk) {
  auto bytes = sample(Compression::kNone);
  const auto chunks = chunks_of(bytes);
  const ChunkIndex& second = chunks.at(1);
  bytes[second.chunk_start_offset + second.chunk_length - 3] ^= 0x40;  // a byte of the last message's data

  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes).ok);
  EXPECT_TRUE(r.report().used_summary);  // the summary is intact
  const auto back = test::read_all(r);
  EXPECT_FALSE(back.status.ok);
  EXPECT_TRUE(contains(back.status.error, "chunk CRC mismatch")) << back.status.error;
  EXPECT_TRUE(contains(back.status.error, "byte " + std::to_string(second.chunk_start_offset))) << back.status.error;
  // Iteration got through the first chunk before it met the second.
  McapReader clean;
  const auto good = sample(Compression::kNone);
  ASSERT_TRUE(clean.open_memory(good).ok);
  MessageFilter first_chunk;
  first_chunk.end_ns = chunks[0].message_end_time + 1;
  EXPECT_EQ(back.messages, test::read_all(clean, first_chunk).messages);
}

TEST(McapCorruption, ScanPassesOverABadChunkAndKeepsTheRest) {
  auto bytes = sample(Compression::kZstd);
  const auto chunks = chunks_of(bytes);
  ASSERT_GE(chunks.size(), 4u);
  bytes[chunks[1].chunk_start_offset + chunks[1].chunk_length - 6] ^= 0xFF;     // inside the zstd frame
  bytes.resize(chunks.back().chunk_start_offset + chunks.back().chunk_length);  // and no summary

  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes).ok);
  ASSERT_EQ(r.report().skipped.size(), 1u);
  EXPECT_TRUE(contains(r.report().skipped[0], "byte " + std::to_string(chunks[1].chunk_start_offset)))
      << r.report().skipped[0];
  EXPECT_EQ(r.report().chunks, chunks.size() - 1);
  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  for (const auto& m : back.messages)
    EXPECT_FALSE(m.log_time >= chunks[1].message_start_time && m.log_time <= chunks[1].message_end_time);
  EXPECT_EQ(back.messages.size(), r.statistics()->message_count);
  EXPECT_GT(back.messages.size(), 0u);
}

TEST(McapCorruption, SummaryCrcMismatchFallsBackToTheScan) {
  auto bytes = sample(Compression::kLz4);
  const auto chunks = chunks_of(bytes);
  const std::uint64_t summary = chunks.back().chunk_start_offset + chunks.back().chunk_length + 200;
  ASSERT_LT(summary, bytes.size() - 40);
  bytes[summary] ^= 0x01;
  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes).ok);
  EXPECT_FALSE(r.report().used_summary);
  EXPECT_TRUE(contains(r.report().summary_problem, "summary CRC mismatch")) << r.report().summary_problem;
  EXPECT_TRUE(r.report().reached_data_end);
  EXPECT_EQ(test::read_all(r).messages.size(), 90u);
}

TEST(McapCorruption, DataSectionCrcIsCheckedOnRequest) {
  auto bytes = sample(Compression::kNone);
  const auto chunks = chunks_of(bytes);
  // A byte of the first message index: covered by the data section CRC only.
  bytes[chunks[0].chunk_start_offset + chunks[0].chunk_length + 12] ^= 0x01;
  McapReader lenient;
  ASSERT_TRUE(lenient.open_memory(bytes).ok);
  EXPECT_EQ(test::read_all(lenient).messages.size(), 90u);

  ReaderOptions strict;
  strict.verify_data_section_crc = true;
  McapReader r;
  const Status st = r.open_memory(bytes, strict);
  EXPECT_FALSE(st.ok);
  EXPECT_TRUE(contains(st.error, "data section CRC mismatch")) << st.error;

  McapReader clean;
  const auto good = sample(Compression::kNone);
  EXPECT_TRUE(clean.open_memory(good, strict).ok);
}

TEST(McapCorruption, ChunkIndexMisstatingItsTimeRangeIsAnErrorNotAMisorder) {
  auto bytes = sample(Compression::kNone);
  const auto chunks = chunks_of(bytes);
  const ChunkIndex& second = chunks.at(1);
  // Find the second chunk's index in the summary by its chunk_start_offset field and
  // shrink its declared end time to its start; a zero summary_crc means "not computed".
  std::vector<std::uint8_t> needle(8);
  for (std::size_t i = 0; i < 8; ++i) needle[i] = static_cast<std::uint8_t>(second.chunk_start_offset >> (8 * i));
  const ChunkIndex& last = chunks.back();
  const auto summary_begin = bytes.begin() + static_cast<long>(last.chunk_start_offset + last.chunk_length);
  const auto at = std::search(summary_begin, bytes.end(), needle.begin(), needle.end());
  ASSERT_NE(at, bytes.end());
  std::copy(at - 16, at - 8, at - 8);  // message_end_time := message_start_time
  std::fill(bytes.end() - 12, bytes.end() - 8, 0);

  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes).ok);
  ASSERT_TRUE(r.report().used_summary) << r.report().summary_problem;
  const auto back = test::read_all(r);
  EXPECT_FALSE(back.status.ok);
  const std::string expected = "byte " + std::to_string(second.chunk_start_offset) + ": chunk holds a message";
  EXPECT_TRUE(contains(back.status.error, expected)) << back.status.error;
}

// A file made of the magic, a Header and then `tail`.
std::vector<std::uint8_t> with_tail(const std::vector<std::uint8_t>& tail) {
  std::vector<std::uint8_t> b(kMcapMagic.begin(), kMcapMagic.end());
  const std::vector<std::uint8_t> header = {0x01, 8, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  b.insert(b.end(), header.begin(), header.end());
  b.insert(b.end(), tail.begin(), tail.end());
  return b;
}

TEST(McapCorruption, HugeRecordLengthStopsTheScanAtItsOffset) {
  const auto b = with_tail({0x06, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 1, 2, 3});
  McapReader r;
  ASSERT_TRUE(r.open_memory(b).ok);
  EXPECT_EQ(r.report().stop_offset, 25u);
  EXPECT_TRUE(contains(r.report().stop_reason, "byte 25: Chunk record declares")) << r.report().stop_reason;
}

TEST(McapCorruption, FieldLengthsBeyondTheirRecordAreErrorsWithOffsets) {
  // A Channel whose topic length says 1000 inside a 12-byte record.
  const auto channel = with_tail({0x04, 12, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0xE8, 0x03, 0, 0, 'a', 'b', 'c', 'd'});
  McapReader r;
  ASSERT_TRUE(r.open_memory(channel).ok);
  ASSERT_EQ(r.report().skipped.size(), 1u);
  EXPECT_TRUE(contains(r.report().skipped[0], "byte 38:")) << r.report().skipped[0];  // the topic's length field
  EXPECT_TRUE(r.channels().empty());

  // A Chunk whose records field claims more than the record holds.
  std::vector<std::uint8_t> chunk = {0x06, 40, 0, 0, 0, 0, 0, 0, 0};
  chunk.resize(9 + 32, 0);  // start, end, uncompressed size, crc, empty compression
  const std::vector<std::uint8_t> records_len = {100, 0, 0, 0, 0, 0, 0, 0};
  chunk.insert(chunk.end(), records_len.begin(), records_len.end());
  McapReader c;
  ASSERT_TRUE(c.open_memory(with_tail(chunk)).ok);
  ASSERT_EQ(c.report().skipped.size(), 1u);
  EXPECT_TRUE(contains(c.report().skipped[0], "byte 74:")) << c.report().skipped[0];

  // A Header whose length runs past the file.
  std::vector<std::uint8_t> header(kMcapMagic.begin(), kMcapMagic.end());
  const std::vector<std::uint8_t> head = {0x01, 0, 0, 0, 0, 0, 0, 0, 1, 0};
  header.insert(header.end(), head.begin(), head.end());
  const Status st = McapReader().open_memory(header);
  EXPECT_FALSE(st.ok);
  EXPECT_TRUE(contains(st.error, "byte 17:")) << st.error;
}

TEST(McapCorruption, ChunkDeclaringMoreThanTheLimitIsRefusedBeforeAllocating) {
  auto bytes = sample(Compression::kZstd, 30, 1 << 20);
  ReaderOptions small;
  small.max_chunk_bytes = 64;
  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes, small).ok);
  const auto back = test::read_all(r);
  EXPECT_FALSE(back.status.ok);
  EXPECT_TRUE(contains(back.status.error, "more than the reader's limit")) << back.status.error;
}

// A cheap in-test fuzz pass: every byte of small files flipped in turn. The libFuzzer
// target in tests/fuzz/record goes further; this runs on every build.
TEST(McapCorruption, NoSingleFlippedByteCrashesTheReader) {
  for (Compression c : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    const auto good = sample(c, 12, 200);
    for (std::size_t i = 0; i < good.size(); ++i) {
      auto bad = good;
      bad[i] ^= 0xFF;
      McapReader r;
      ReaderOptions opt;
      opt.max_chunk_bytes = 1 << 20;
      opt.verify_data_section_crc = (i % 2) == 0;
      if (!r.open_memory(bad, opt).ok) continue;
      const auto back = test::read_all(r);
      EXPECT_LE(back.messages.size(), 12u) << i;
    }
  }
}

}  // namespace
}  // namespace teleop::record
