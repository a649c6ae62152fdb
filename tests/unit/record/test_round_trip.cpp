// What goes into McapWriter comes out of McapReader unchanged: bytes, stamps, channels,
// schemas and counts, in log-time order, with each compression.
#include <algorithm>
#include <numeric>
#include <random>

#include "record_test_support.hpp"

namespace teleop::record {
namespace {

using test::ReadMessage;

const std::string kStateIdl = "module teleop { module msg { @final struct State { double q[4]; }; }; };\n";

struct Written {
  std::vector<ReadMessage> messages;  // in log-time order
};

// Three topics on two schemas, `n` messages, chunks of `chunk_bytes`.
Written write_sample(const std::string& path, Compression c, std::uint64_t chunk_bytes, std::uint32_t n) {
  Written out;
  McapWriter w;
  EXPECT_TRUE(w.open(path, test::small_chunks(chunk_bytes, c)).ok);
  const auto state = w.add_schema("teleop::msg::State", kStateIdl);
  const auto cmd = w.add_schema("teleop::msg::Command", std::string("module teleop { };"));
  const std::uint16_t ch[3] = {w.add_channel("/leader/state", state.value, {{"qos", "reliable"}}).value,
                               w.add_channel("/follower/state", state.value).value,
                               w.add_channel("/leader/command", cmd.value).value};
  const char* topics[3] = {"/leader/state", "/follower/state", "/leader/command"};
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint64_t t = 1'000'000'000ull + i * 1'000'000ull;
    const auto p = test::payload(i);
    EXPECT_TRUE(w.write(ch[i % 3], i, t, t - 500, p).ok);
    out.messages.push_back({topics[i % 3], i, t, t - 500, p});
  }
  EXPECT_TRUE(w.close().ok);
  return out;
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, MessagesSchemasChannelsAndCountsSurvive) {
  const std::string path = test::scratch_path();
  const Written in = write_sample(path, GetParam(), 4096, 900);

  McapReader r;
  const Status st = r.open(path);
  ASSERT_TRUE(st.ok) << st.error;
  EXPECT_TRUE(r.report().used_summary) << r.report().summary_problem;
  EXPECT_EQ(r.header().library, default_library_name());
  EXPECT_EQ(r.header().profile, "");

  ASSERT_EQ(r.schemas().size(), 2u);
  const Schema& s = r.schemas().at(1);
  EXPECT_EQ(s.name, "teleop::msg::State");
  EXPECT_EQ(s.encoding, "omgidl");
  EXPECT_EQ(std::string(s.data.begin(), s.data.end()), kStateIdl);
  ASSERT_EQ(r.channels().size(), 3u);
  const Channel& c = r.channels().at(1);
  EXPECT_EQ(c.topic, "/leader/state");
  EXPECT_EQ(c.message_encoding, "cdr");
  EXPECT_EQ(c.schema_id, 1);
  EXPECT_EQ(c.metadata.at("qos"), "reliable");
  EXPECT_EQ(r.channels().at(3).schema_id, 2);

  ASSERT_TRUE(r.statistics().has_value());
  const Statistics& stats = *r.statistics();
  EXPECT_EQ(stats.message_count, 900u);
  EXPECT_EQ(stats.schema_count, 2u);
  EXPECT_EQ(stats.channel_count, 3u);
  EXPECT_EQ(stats.channel_message_counts.at(1), 300u);
  EXPECT_EQ(stats.channel_message_counts.at(2), 300u);
  EXPECT_EQ(stats.channel_message_counts.at(3), 300u);
  EXPECT_EQ(stats.message_start_time, in.messages.front().log_time);
  EXPECT_EQ(stats.message_end_time, in.messages.back().log_time);
  EXPECT_GT(stats.chunk_count, 5u);
  EXPECT_EQ(stats.chunk_count, r.chunk_indexes().size());
  for (const auto& ci : r.chunk_indexes()) {
    EXPECT_EQ(ci.compression, compression_name(GetParam()));
    EXPECT_EQ(ci.message_index_offsets.size(), 3u);
  }

  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  EXPECT_EQ(back.messages, in.messages);
}

TEST_P(McapRoundTrip, ScanOfAnUnclosedFileGivesTheSameMessages) {
  const std::string path = test::scratch_path();
  const Written in = write_sample(path, GetParam(), 4096, 300);
  auto bytes = test::file_bytes(path);
  McapReader indexed;
  ASSERT_TRUE(indexed.open_memory(bytes).ok);
  bytes.resize(indexed.chunk_indexes().back().chunk_start_offset + indexed.chunk_indexes().back().chunk_length);

  McapReader r;
  ASSERT_TRUE(r.open_memory(bytes).ok);
  EXPECT_FALSE(r.report().used_summary);
  EXPECT_EQ(r.report().chunks, indexed.chunk_indexes().size());
  EXPECT_EQ(r.statistics()->message_count, 300u);
  EXPECT_EQ(r.statistics()->channel_message_counts, indexed.statistics()->channel_message_counts);
  EXPECT_EQ(test::read_all(r).messages, in.messages);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                         test::compression_param_name);

TEST(McapRecord, ManyChannelsAndSchemasKeepTheirIds) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path, test::small_chunks(16384)).ok);
  constexpr int kSchemas = 40, kChannels = 300;
  for (int i = 0; i < kSchemas; ++i)
    ASSERT_EQ(w.add_schema("T" + std::to_string(i), "struct T" + std::to_string(i) + " { long x; };").value, i + 1);
  for (int i = 0; i < kChannels; ++i)
    ASSERT_EQ(w.add_channel("/t/" + std::to_string(i), static_cast<std::uint16_t>(i % kSchemas + 1),
                            {{"index", std::to_string(i)}})
                  .value,
              i + 1);
  for (std::uint32_t i = 0; i < 3000; ++i)
    ASSERT_TRUE(w.write(static_cast<std::uint16_t>(i % kChannels + 1), i, i, i, test::payload(i)).ok);
  ASSERT_TRUE(w.close().ok);

  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  ASSERT_EQ(r.schemas().size(), static_cast<std::size_t>(kSchemas));
  ASSERT_EQ(r.channels().size(), static_cast<std::size_t>(kChannels));
  EXPECT_EQ(r.channels().at(123).metadata.at("index"), "122");
  EXPECT_EQ(r.statistics()->channel_message_counts.size(), static_cast<std::size_t>(kChannels));
  std::size_t n = 0;
  MessageCursor cur = r.messages();
  MessageView m;
  while (cur.next(m)) {
    const int ch = m.channel->id - 1;
    EXPECT_EQ(m.channel->topic, "/t/" + std::to_string(ch));
    ASSERT_NE(m.schema, nullptr);
    EXPECT_EQ(m.schema->name, "T" + std::to_string(ch % kSchemas));
    EXPECT_EQ(m.sequence % kChannels, static_cast<std::uint32_t>(ch));
    ++n;
  }
  EXPECT_TRUE(cur.status().ok) << cur.status().error;
  EXPECT_EQ(n, 3000u);
}

TEST(McapRecord, OutOfOrderLogTimesComeOutSortedAcrossOverlappingChunks) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path, test::small_chunks(2048)).ok);
  const auto ch = w.add_channel("/jittery", 0).value;
  // Stamps shuffled within windows of 200 that overlap chunk boundaries, with duplicates.
  std::vector<std::uint64_t> times(1200);
  std::iota(times.begin(), times.end(), 0);
  for (auto& t : times) t /= 2;
  std::mt19937 rng(7);
  for (std::size_t i = 0; i + 200 <= times.size(); i += 100)
    std::shuffle(times.begin() + static_cast<long>(i), times.begin() + static_cast<long>(i + 200), rng);
  for (std::uint32_t i = 0; i < times.size(); ++i) ASSERT_TRUE(w.write(ch, i, times[i], times[i], test::payload(i)).ok);
  ASSERT_TRUE(w.close().ok);

  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  ASSERT_GT(r.chunk_indexes().size(), 3u);
  bool overlapping = false;
  for (std::size_t i = 1; i < r.chunk_indexes().size(); ++i)
    overlapping |= r.chunk_indexes()[i].message_start_time < r.chunk_indexes()[i - 1].message_end_time;
  EXPECT_TRUE(overlapping);  // otherwise the test would not exercise the merge
  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  ASSERT_EQ(back.messages.size(), times.size());
  for (std::size_t i = 1; i < back.messages.size(); ++i) {
    ASSERT_LE(back.messages[i - 1].log_time, back.messages[i].log_time) << i;
    if (back.messages[i - 1].log_time == back.messages[i].log_time) {  // ties: written order
      EXPECT_LT(back.messages[i - 1].sequence, back.messages[i].sequence);
    }
  }
  for (const auto& m : back.messages) EXPECT_EQ(m.data, test::payload(m.sequence));
}

TEST(McapRecord, FilterByTopicAndHalfOpenTimeRange) {
  const std::string path = test::scratch_path();
  const Written in = write_sample(path, Compression::kZstd, 1024, 600);
  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  MessageFilter f;
  f.topics = {"/follower/state", "/leader/command"};
  f.start_ns = in.messages[100].log_time;
  f.end_ns = in.messages[400].log_time;
  std::vector<ReadMessage> expected;
  for (const auto& m : in.messages)
    if (m.topic != "/leader/state" && m.log_time >= f.start_ns && m.log_time < f.end_ns) expected.push_back(m);
  EXPECT_EQ(expected.size(), 200u);
  EXPECT_EQ(test::read_all(r, f).messages, expected);

  MessageFilter none;
  none.topics = {"/no/such/topic"};
  EXPECT_TRUE(test::read_all(r, none).messages.empty());
}

TEST(McapRecord, SchemalessChannelHasNoSchema) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path).ok);
  const auto ch = w.add_channel("/raw", 0, {}, "json");
  ASSERT_TRUE(ch.status.ok);
  ASSERT_TRUE(w.write(ch.value, 1, 5, 5, std::vector<std::uint8_t>{'{', '}'}).ok);
  ASSERT_TRUE(w.close().ok);
  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  MessageCursor cur = r.messages();
  MessageView m;
  ASSERT_TRUE(cur.next(m));
  EXPECT_EQ(m.schema, nullptr);
  EXPECT_EQ(m.channel->message_encoding, "json");
  EXPECT_FALSE(cur.next(m));
  EXPECT_TRUE(cur.status().ok);
}

TEST(McapRecord, MessageLargerThanTheChunkSizeGetsAChunkOfItsOwn) {
  const std::string path = test::scratch_path();
  WriterOptions opt = test::small_chunks(1000);
  opt.sync = SyncMode::kFsync;
  McapWriter w;
  ASSERT_TRUE(w.open(path, opt).ok);
  const auto ch = w.add_channel("/cloud", 0).value;
  std::vector<std::uint8_t> big(100000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>(i * 13);
  ASSERT_TRUE(w.write(ch, 0, 1, 1, test::payload(0)).ok);
  ASSERT_TRUE(w.write(ch, 1, 2, 2, big).ok);
  ASSERT_TRUE(w.write(ch, 2, 3, 3, test::payload(2)).ok);
  ASSERT_TRUE(w.close().ok);
  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  EXPECT_EQ(r.chunk_indexes().size(), 2u);
  const auto back = test::read_all(r);
  ASSERT_EQ(back.messages.size(), 3u);
  EXPECT_EQ(back.messages[1].data, big);
}

TEST(McapRecord, FlushChunkClosesTheOpenChunkEarly) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path).ok);
  const auto ch = w.add_channel("/a", 0).value;
  ASSERT_TRUE(w.write(ch, 0, 1, 1, test::payload(0)).ok);
  ASSERT_TRUE(w.flush_chunk().ok);
  const std::uint64_t after_first = w.bytes_written();
  EXPECT_GT(after_first, 25u);
  ASSERT_TRUE(w.flush_chunk().ok);  // nothing open: no empty chunk
  EXPECT_EQ(w.bytes_written(), after_first);
  ASSERT_TRUE(w.write(ch, 1, 2, 2, test::payload(1)).ok);
  ASSERT_TRUE(w.close().ok);
  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  EXPECT_EQ(r.chunk_indexes().size(), 2u);
  EXPECT_EQ(test::read_all(r).messages.size(), 2u);
}

TEST(McapRecord, EmptyRecordingOpensWithZeroCounts) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path).ok);
  ASSERT_TRUE(w.close().ok);
  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  EXPECT_TRUE(r.report().used_summary) << r.report().summary_problem;
  EXPECT_EQ(r.statistics()->message_count, 0u);
  EXPECT_TRUE(r.chunk_indexes().empty());
  EXPECT_TRUE(test::read_all(r).messages.empty());
}

TEST(McapWriterErrors, AreReturnedNotThrown) {
  McapWriter w;
  EXPECT_FALSE(w.write(1, 0, 0, 0, {}).ok);
  EXPECT_FALSE(w.close().ok);
  const Status bad_dir = w.open("/nonexistent-dir/x.mcap");
  EXPECT_FALSE(bad_dir.ok);
  EXPECT_NE(bad_dir.error.find("/nonexistent-dir/x.mcap"), std::string::npos);

  ASSERT_TRUE(w.open(test::scratch_path()).ok);
  EXPECT_FALSE(w.open(test::scratch_path(".other.mcap")).ok);
  EXPECT_FALSE(w.add_channel("/x", 7).status.ok);  // no schema 7
  const auto ch = w.add_channel("/x", 0).value;
  EXPECT_FALSE(w.write(static_cast<std::uint16_t>(ch + 1), 0, 0, 0, {}).ok);
  EXPECT_TRUE(w.write(ch, 0, 0, 0, {}).ok);
  EXPECT_TRUE(w.close().ok);
  EXPECT_FALSE(w.is_open());
}

TEST(McapReaderErrors, NotMcapAndMissingFilesAreErrors) {
  McapReader r;
  const Status missing = r.open("/nonexistent-dir/x.mcap");
  EXPECT_FALSE(missing.ok);
  const std::vector<std::uint8_t> text(100, 'x');
  const Status not_mcap = r.open_memory(text);
  EXPECT_FALSE(not_mcap.ok);
  EXPECT_NE(not_mcap.error.find("byte 0"), std::string::npos) << not_mcap.error;
  EXPECT_TRUE(r.schemas().empty());
  MessageView m;
  MessageCursor cur = r.messages();
  EXPECT_FALSE(cur.next(m));
}

}  // namespace
}  // namespace teleop::record
