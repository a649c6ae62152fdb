#include "record_codec.hpp"

namespace teleop::record::detail {

void write_message(ByteWriter& w, const MessageRecord& m) {
  const std::size_t at = w.begin(Opcode::kMessage);
  w.put_all(fields(m));
  w.raw(m.data);
  w.end(at);
}

void write_chunk_head(ByteWriter& w, const ChunkHead& h) {
  const RecordPrefix prefix{static_cast<std::uint8_t>(Opcode::kChunk),
                            8 + 8 + 8 + 4 + 4 + h.compression.size() + 8 + h.compressed_size};
  w.put_all(fields(prefix));
  w.put_all(fields(h));
}

bool parse_message(ByteCursor& c, MessageRecord& m) { return parse_record(c, m) && c.bytes(c.remaining(), m.data); }

bool parse_chunk(ByteCursor& c, ChunkHead& h, std::span<const std::uint8_t>& records) {
  return parse_record(c, h) && c.bytes(h.compressed_size, records, "chunk records");
}

Status for_each_record(std::span<const std::uint8_t> bytes, std::uint64_t base_offset,
                       const std::function<bool(const RecordView&)>& visit) {
  ByteCursor c(bytes, base_offset);
  while (c.remaining() > 0) {
    RecordView r;
    r.offset = c.offset();
    RecordPrefix p;
    if (c.remaining() < kRecordPrefixBytes || !parse_record(c, p))
      return Status::failure(
          at_byte(r.offset, "record prefix cut short (" + std::to_string(c.remaining()) + " of 9 bytes)"));
    r.opcode = p.opcode;
    if (r.opcode == 0) return Status::failure(at_byte(r.offset, "opcode 0 is not a record"));
    if (p.length > c.remaining())
      return Status::failure(at_byte(r.offset, "record of " + std::to_string(p.length) +
                                                   " bytes runs past its section (" + std::to_string(c.remaining()) +
                                                   " left)"));
    (void)c.bytes(p.length, r.content);
    if (!visit(r)) break;
  }
  return Status::success();
}

std::string at_byte(std::uint64_t offset, std::string_view text) {
  return "byte " + std::to_string(offset) + ": " + std::string(text);
}

}  // namespace teleop::record::detail
