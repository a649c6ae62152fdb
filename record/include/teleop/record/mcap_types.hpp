// The MCAP records this library writes and reads (https://mcap.dev/spec), as plain
// structs. Field names follow the specification so a reader of both can match them up.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::record {

// 0x89 "MCAP" then the major version '0', "\r\n": opens and closes every file.
inline constexpr std::array<std::uint8_t, 8> kMcapMagic = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// How a chunk's records are compressed: zstd frames, LZ4 frames, or not at all.
enum class Compression : std::uint8_t { kNone, kZstd, kLz4 };
// The Chunk record's `compression` string: "", "zstd" or "lz4".
[[nodiscard]] std::string_view compression_name(Compression c) noexcept;

// Every record starts with a 1-byte opcode and a uint64 content length.
inline constexpr std::uint64_t kRecordPrefixBytes = 9;
// The Footer cannot be extended: its content is always 8 + 8 + 4 bytes.
inline constexpr std::uint64_t kFooterContentBytes = 20;
// Nor the Data End record: one uint32.
inline constexpr std::uint64_t kDataEndContentBytes = 4;

struct Header {
  std::string profile;
  std::string library;
};

struct Schema {
  std::uint16_t id = 0;  // 0 is not a schema: channels use it for "no schema"
  std::string name;
  std::string encoding;
  std::vector<std::uint8_t> data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  // ns, 0 when there are no messages
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // of the Chunk record, from the start of the file
  std::uint64_t chunk_length = 0;        // of the whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;  // "", "zstd" or "lz4"
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

}  // namespace teleop::record
