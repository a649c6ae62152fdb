// Crash safety: a recording cut short anywhere (power cut, SIGKILL, full disk) still
// gives every message of every chunk that reached the file, and says where it stopped.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "record_test_support.hpp"

namespace teleop::record {
namespace {

using test::ReadMessage;

struct Recording {
  std::vector<std::uint8_t> bytes;
  std::vector<ReadMessage> messages;
  std::vector<std::uint32_t> chunk_of;  // the chunk each message went into
};

Recording record_chunks(Compression c, std::uint32_t n) {
  const std::string path = test::scratch_path();
  Recording out;
  McapWriter w;
  EXPECT_TRUE(w.open(path, test::small_chunks(700, c)).ok);
  const auto schema = w.add_schema("teleop::msg::State", std::string("struct State { double q; };")).value;
  const std::uint16_t ch[2] = {w.add_channel("/a", schema).value, w.add_channel("/b", schema).value};
  for (std::uint32_t i = 0; i < n; ++i) {
    out.chunk_of.push_back(w.statistics().chunk_count);  // the write may close this chunk, not an earlier one
    const auto p = test::payload(i);
    EXPECT_TRUE(w.write(ch[i % 2], i, 100 + i, 100 + i, p).ok);
    out.messages.push_back({i % 2 ? "/b" : "/a", i, 100 + i, 100 + i, p});
  }
  EXPECT_TRUE(w.close().ok);
  out.bytes = test::file_bytes(path);
  return out;
}

class McapTruncation : public ::testing::TestWithParam<Compression> {};

TEST_P(McapTruncation, EveryCutInTheLastTwoChunksAndSummaryKeepsTheCompleteChunks) {
  const Recording rec = record_chunks(GetParam(), 120);
  McapReader full;
  ASSERT_TRUE(full.open_memory(rec.bytes).ok);
  const auto& chunks = full.chunk_indexes();
  ASSERT_GE(chunks.size(), 5u);
  const std::uint64_t from = chunks[chunks.size() - 2].chunk_start_offset;

  for (std::uint64_t cut = from; cut < rec.bytes.size(); ++cut) {
    std::vector<ReadMessage> expected;
    for (std::size_t i = 0; i < rec.messages.size(); ++i) {
      const auto& ci = chunks[rec.chunk_of[i]];
      if (ci.chunk_start_offset + ci.chunk_length <= cut) expected.push_back(rec.messages[i]);
    }
    McapReader r;
    const Status st = r.open_memory(std::span(rec.bytes).first(cut));
    ASSERT_TRUE(st.ok) << "cut " << cut << ": " << st.error;
    EXPECT_FALSE(r.report().used_summary) << cut;
    const auto back = test::read_all(r);
    ASSERT_TRUE(back.status.ok) << "cut " << cut << ": " << back.status.error;
    ASSERT_EQ(back.messages, expected) << "cut " << cut;
    EXPECT_EQ(r.statistics()->message_count, expected.size());
    if (!r.report().reached_data_end) {
      EXPECT_FALSE(r.report().stop_reason.empty());
      EXPECT_LE(r.report().stop_offset, cut);
      EXPECT_NE(r.report().stop_reason.find("byte " + std::to_string(r.report().stop_offset)), std::string::npos)
          << r.report().stop_reason;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapTruncation,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                         test::compression_param_name);

TEST(McapRecovery, CutInsideAChunkNamesTheChunkAndItsOffset) {
  const Recording rec = record_chunks(Compression::kZstd, 60);
  McapReader full;
  ASSERT_TRUE(full.open_memory(rec.bytes).ok);
  const ChunkIndex& third = full.chunk_indexes().at(2);
  McapReader r;
  ASSERT_TRUE(r.open_memory(std::span(rec.bytes).first(third.chunk_start_offset + 20)).ok);
  EXPECT_FALSE(r.report().reached_data_end);
  EXPECT_EQ(r.report().stop_offset, third.chunk_start_offset);
  EXPECT_NE(r.report().stop_reason.find("Chunk record declares"), std::string::npos) << r.report().stop_reason;
  EXPECT_NE(r.report().summary_problem.find("closing magic"), std::string::npos) << r.report().summary_problem;
  EXPECT_EQ(r.report().chunks, 2u);
}

// The writer writes messages until `chunks` chunks are complete, then three more
// into the open chunk; returns how many went into complete chunks.
std::uint32_t write_until(McapWriter& w, std::uint32_t chunks) {
  const auto ch = w.add_channel("/state", 0).value;
  std::uint32_t i = 0, complete = 0;
  while (w.statistics().chunk_count < chunks) (void)w.write(ch, i, i, i, test::payload(i)), complete = ++i;
  for (int k = 0; k < 3; ++k, ++i) (void)w.write(ch, i, i, i, test::payload(i));
  return complete;
}

TEST(McapRecovery, WriterKilledWithSigkillLeavesItsCompleteChunksReadable) {
  const std::string path = test::scratch_path();
  const WriterOptions opt = test::small_chunks(2000);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    McapWriter w;
    if (!w.open(path, opt).ok) ::_exit(2);
    (void)write_until(w, 4);
    ::kill(::getpid(), SIGKILL);  // no destructor, no close(): as a crash
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;

  McapWriter same;  // the same deterministic sequence, to know what the child had completed
  ASSERT_TRUE(same.open(test::scratch_path(".reference.mcap"), opt).ok);
  const std::uint32_t complete = write_until(same, 4);

  McapReader r;
  ASSERT_TRUE(r.open(path).ok);
  EXPECT_FALSE(r.report().used_summary);
  EXPECT_EQ(r.report().chunks, 4u);
  EXPECT_NE(r.report().stop_reason.find("without a Data End"), std::string::npos) << r.report().stop_reason;
  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  ASSERT_EQ(back.messages.size(), complete);
  for (std::uint32_t i = 0; i < complete; ++i) {
    EXPECT_EQ(back.messages[i].sequence, i);
    EXPECT_EQ(back.messages[i].data, test::payload(i));
  }
  EXPECT_EQ(r.statistics()->channel_message_counts.at(1), complete);
}

}  // namespace
}  // namespace teleop::record
