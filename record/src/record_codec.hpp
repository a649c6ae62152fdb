// The MCAP records as the writer and the reader both see them. Each record's fields are
// listed once, in file order (fields() below), and that one list drives both
// serialisation and parsing, so the two cannot disagree on a field's place. Parsers
// read the known fields and ignore what follows: the spec lets records grow new fields.
#pragma once

#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "byte_cursor.hpp"
#include "byte_writer.hpp"
#include "teleop/record/mcap_types.hpp"
#include "teleop/record/status.hpp"

namespace teleop::record::detail {

// What starts every record: its opcode and its content length.
struct RecordPrefix {
  std::uint8_t opcode = 0;
  std::uint64_t length = 0;
};

// A Message record; `data` runs to the end of the record.
struct MessageRecord {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::uint8_t> data;
};

// The Chunk record's fields; its (compressed) records follow, compressed_size bytes.
struct ChunkHead {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
};

struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> entries;  // (log_time, offset in the uncompressed chunk)
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0, group_length = 0;
};
struct Footer {
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};
struct DataEnd {
  std::uint32_t data_section_crc = 0;
};

// R or const R: writing takes the record const, parsing fills it.
template <class S, class R>
concept RecordOf = std::same_as<std::remove_const_t<S>, R>;

inline auto fields(RecordOf<RecordPrefix> auto& r) { return std::tie(r.opcode, r.length); }
inline auto fields(RecordOf<Header> auto& r) { return std::tie(r.profile, r.library); }
inline auto fields(RecordOf<Schema> auto& r) { return std::tie(r.id, r.name, r.encoding, r.data); }
inline auto fields(RecordOf<Channel> auto& r) {
  return std::tie(r.id, r.schema_id, r.topic, r.message_encoding, r.metadata);
}
inline auto fields(RecordOf<MessageRecord> auto& r) {
  return std::tie(r.channel_id, r.sequence, r.log_time, r.publish_time);
}
inline auto fields(RecordOf<ChunkHead> auto& r) {
  return std::tie(r.message_start_time, r.message_end_time, r.uncompressed_size, r.uncompressed_crc, r.compression,
                  r.compressed_size);
}
inline auto fields(RecordOf<MessageIndex> auto& r) { return std::tie(r.channel_id, r.entries); }
inline auto fields(RecordOf<ChunkIndex> auto& r) {
  return std::tie(r.message_start_time, r.message_end_time, r.chunk_start_offset, r.chunk_length,
                  r.message_index_offsets, r.message_index_length, r.compression, r.compressed_size,
                  r.uncompressed_size);
}
inline auto fields(RecordOf<Statistics> auto& r) {
  return std::tie(r.message_count, r.schema_count, r.channel_count, r.attachment_count, r.metadata_count, r.chunk_count,
                  r.message_start_time, r.message_end_time, r.channel_message_counts);
}
inline auto fields(RecordOf<SummaryOffset> auto& r) { return std::tie(r.group_opcode, r.group_start, r.group_length); }
inline auto fields(RecordOf<Footer> auto& r) {
  return std::tie(r.summary_start, r.summary_offset_start, r.summary_crc);
}
inline auto fields(RecordOf<DataEnd> auto& r) { return std::tie(r.data_section_crc); }

template <class R>
void write_record(ByteWriter& w, Opcode op, const R& r) {
  const std::size_t at = w.begin(op);
  w.put_all(fields(r));
  w.end(at);
}
void write_message(ByteWriter& w, const MessageRecord& m);
// The Chunk record up to its records, which follow it in the file without being copied.
void write_chunk_head(ByteWriter& w, const ChunkHead& h);

template <class R>
[[nodiscard]] bool parse_record(ByteCursor& c, R& r) {
  return c.get_all(fields(r));
}
[[nodiscard]] bool parse_message(ByteCursor& c, MessageRecord& m);
// `records` is the Chunk's records field, compressed as `h.compression` says.
[[nodiscard]] bool parse_chunk(ByteCursor& c, ChunkHead& h, std::span<const std::uint8_t>& records);

// One record found in a buffer: its opcode, content and where the record starts in the file.
struct RecordView {
  std::uint8_t opcode = 0;
  std::span<const std::uint8_t> content;
  std::uint64_t offset = 0;  // of the opcode byte
  [[nodiscard]] std::uint64_t content_offset() const { return offset + kRecordPrefixBytes; }
};

// Walks the records packed in `bytes` (a chunk's records, the summary section), calling
// `visit` for each until it returns false. Fails, naming the byte, when a record's
// length runs past the buffer or its opcode is 0.
Status for_each_record(std::span<const std::uint8_t> bytes, std::uint64_t base_offset,
                       const std::function<bool(const RecordView&)>& visit);

// "byte N: text": the form of every reader error.
[[nodiscard]] std::string at_byte(std::uint64_t offset, std::string_view text);

}  // namespace teleop::record::detail
