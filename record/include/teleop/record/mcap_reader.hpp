// Reads MCAP files: a complete file through its summary (footer -> summary -> chunk
// indexes, CRCs checked), and a file cut short by a crash by scanning its records from
// the start, recovering every message of every complete chunk and saying where and why
// the scan stopped. Messages come out in log-time order, optionally filtered by topic
// and time. Every length field is checked against what is there before it is used: a
// malformed file gives an error naming the byte offset.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "teleop/record/mcap_types.hpp"
#include "teleop/record/status.hpp"

namespace teleop::record {

struct ReaderOptions {
  // A chunk whose records would decompress to more is refused (the size is read from
  // the file, so without a cap a corrupt length could ask for any amount of memory).
  std::uint64_t max_chunk_bytes = 1ull << 30;
  // Read the whole data section at open() and check the Data End CRC. Off by default:
  // chunk CRCs already cover every message, and this doubles the reading of a big file.
  bool verify_data_section_crc = false;
};

// How open() got at the file's contents.
struct ReadReport {
  bool used_summary = false;    // true: through the footer and summary (an intact file)
  std::string summary_problem;  // why the summary was not used ("" when it was)
  // Linear scan only (used_summary false):
  bool reached_data_end = false;     // the scan met the Data End record: no record lost
  std::uint64_t stop_offset = 0;     // byte where the scan stopped
  std::string stop_reason;           // why, when it stopped before Data End
  std::vector<std::string> skipped;  // chunks passed over (bad CRC, undecodable), each "byte N: why"
  std::uint64_t chunks = 0;          // chunks whose messages are readable
};

// One message as iteration hands it out. `data` (and the pointers) stay valid until
// the next call to MessageCursor::next() or the reader is closed.
struct MessageView {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  // nullptr for a schemaless channel
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;
};

struct MessageFilter {
  std::vector<std::string> topics;                                   // empty: every topic
  std::uint64_t start_ns = 0;                                        // log_time >= start_ns
  std::uint64_t end_ns = std::numeric_limits<std::uint64_t>::max();  // log_time < end_ns
};

class McapReader;

// Pull-style iteration in log-time order (ties in file order). Decompresses a chunk
// only when the merge reaches its first message, so memory stays at the chunks that
// overlap in time, not the file.
class MessageCursor {
 public:
  MessageCursor(MessageCursor&&) noexcept;
  MessageCursor& operator=(MessageCursor&&) noexcept;
  ~MessageCursor();

  // The next message; false at the end or on an error (then status() says which).
  [[nodiscard]] bool next(MessageView& out);
  [[nodiscard]] const Status& status() const;

 private:
  friend class McapReader;
  struct Impl;
  explicit MessageCursor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class McapReader {
 public:
  McapReader();
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // Opens a file. Fails only when nothing is readable (not MCAP, no Header, I/O error,
  // or a requested data-section CRC mismatch); a damaged tail is not a failure: see report().
  Status open(const std::string& path, const ReaderOptions& options = {});
  // The same over bytes in memory, which must outlive the reader (tests, fuzzing).
  Status open_memory(std::span<const std::uint8_t> bytes, const ReaderOptions& options = {});
  void close();

  [[nodiscard]] const Header& header() const;
  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const;
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const;
  // From the summary's Statistics record, or counted by the scan of a damaged file.
  [[nodiscard]] const std::optional<Statistics>& statistics() const;
  // Where each readable chunk is (from the summary, or rebuilt by the scan).
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const;
  [[nodiscard]] const ReadReport& report() const;

  // Iterates the messages; the cursor must not outlive the reader. A chunk that fails
  // its CRC or does not decode ends the iteration with an error naming its offset.
  [[nodiscard]] MessageCursor messages(const MessageFilter& filter = {}) const;

  struct State;  // opaque, defined in src/reader_state.hpp

 private:
  Status open_source(const ReaderOptions& options);
  std::unique_ptr<State> s_;
};

}  // namespace teleop::record
