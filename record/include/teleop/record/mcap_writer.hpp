// Writes an MCAP file (https://mcap.dev/spec) of DDS samples: each message's CDR bytes
// go in as given, never re-encoded, with the IDL text as its schema. Messages are
// batched into chunks (optionally zstd / lz4 compressed) and each completed chunk is
// handed to the kernel at once, so a recorder killed mid-run leaves a file whose
// complete chunks McapReader recovers. close() adds the summary that makes the file
// indexed. Single-threaded: one recorder thread owns a writer. No call throws.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "teleop/record/mcap_types.hpp"
#include "teleop/record/status.hpp"

namespace teleop::record {

enum class SyncMode : std::uint8_t {
  kWrite,  // each chunk written to the kernel (and its disk write started): survives a crash or SIGKILL
  kFsync,  // and fdatasync()ed: survives power loss too, at a disk round trip per chunk
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  std::uint64_t chunk_size_bytes = 1u << 20;  // a chunk closes once its uncompressed records reach this
  SyncMode sync = SyncMode::kWrite;
  std::string profile;                 // the Header's profile: none of the well-known ones fits DDS/CDR
  std::optional<std::string> library;  // the Header's library; unset: "teleop <version>"
};

// "teleop <project version>": what the Header's library field says by default.
[[nodiscard]] std::string default_library_name();

class McapWriter {
 public:
  McapWriter();
  ~McapWriter();  // closes the file if still open; errors then are lost: call close()
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates (truncates) `path` and writes the magic and the Header.
  Status open(const std::string& path, const WriterOptions& options = {});

  // A schema for the channels that follow; returns its id (1, 2, ...). For DDS types:
  // name "teleop::msg::State", data the IDL text, encoding "omgidl".
  Result<std::uint16_t> add_schema(const std::string& name, std::span<const std::uint8_t> data,
                                   const std::string& encoding = "omgidl");
  Result<std::uint16_t> add_schema(const std::string& name, const std::string& idl_text,
                                   const std::string& encoding = "omgidl");
  // A channel (topic) on a schema from add_schema, or 0 for none; returns its id (1, 2, ...).
  Result<std::uint16_t> add_channel(const std::string& topic, std::uint16_t schema_id,
                                    const std::map<std::string, std::string>& metadata = {},
                                    const std::string& message_encoding = "cdr");

  // One message. Log times need not be increasing: readers sort them.
  Status write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
               std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);

  // Writes the open chunk now, even if below the target size (e.g. on a timer, to bound
  // what a crash can lose).
  Status flush_chunk();

  // Writes the last chunk, the Data End record, the summary (schemas, channels,
  // statistics, chunk indexes), the summary offsets, the footer and the closing magic.
  Status close();

  [[nodiscard]] bool is_open() const;
  // Counts so far (message_count includes the open chunk).
  [[nodiscard]] const Statistics& statistics() const;
  // Bytes written to the file so far (the open chunk not included).
  [[nodiscard]] std::uint64_t bytes_written() const;

  struct State;  // opaque, defined in mcap_writer.cpp

 private:
  std::unique_ptr<State> s_;
};

}  // namespace teleop::record
