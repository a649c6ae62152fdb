#include "chunk_loader.hpp"

#include <string>

#include "teleop/record/crc32.hpp"

namespace teleop::record::detail {

Status ChunkLoader::decode(std::span<const std::uint8_t> content, std::uint64_t content_offset, ChunkHead& head,
                           std::vector<std::uint8_t>& records) {
  ByteCursor c(content, content_offset);
  std::span<const std::uint8_t> packed;
  if (!parse_chunk(c, head, packed)) return Status::failure(c.error());
  const std::uint64_t chunk_offset = content_offset - kRecordPrefixBytes;
  Compression kind{};
  if (!parse_compression(head.compression, kind))
    return Status::failure(at_byte(chunk_offset, "chunk compression '" + head.compression + "' is not supported"));
  if (head.uncompressed_size > max_bytes_)
    return Status::failure(at_byte(chunk_offset, "chunk declares " + std::to_string(head.uncompressed_size) +
                                                     " uncompressed bytes, more than the reader's limit of " +
                                                     std::to_string(max_bytes_)));
  if (auto st = decompressor_.decompress(kind, packed, head.uncompressed_size, records); !st.ok)
    return Status::failure(at_byte(chunk_offset, st.error));
  if (head.uncompressed_crc != 0) {
    const std::uint32_t got = crc32(records);
    if (got != head.uncompressed_crc)
      return Status::failure(at_byte(chunk_offset, "chunk CRC mismatch (stored " +
                                                       std::to_string(head.uncompressed_crc) + ", computed " +
                                                       std::to_string(got) + ")"));
  }
  return Status::success();
}

Status ChunkLoader::load(ByteSource& src, std::uint64_t offset, std::uint64_t length, ChunkHead& head,
                         std::vector<std::uint8_t>& records) {
  if (length < kRecordPrefixBytes)
    return Status::failure(at_byte(offset, "chunk index gives a chunk length of " + std::to_string(length)));
  if (auto st = src.read(offset, length, raw_); !st.ok) return st;
  ByteCursor c(raw_, offset);
  RecordPrefix p;
  if (!parse_record(c, p)) return Status::failure(c.error());
  if (p.opcode != static_cast<std::uint8_t>(Opcode::kChunk))
    return Status::failure(
        at_byte(offset, "chunk index points at opcode " + std::to_string(p.opcode) + ", not a Chunk"));
  if (p.length != length - kRecordPrefixBytes)
    return Status::failure(at_byte(offset, "Chunk record is " + std::to_string(p.length) + " bytes, its index says " +
                                               std::to_string(length - kRecordPrefixBytes)));
  return decode(c.rest(), offset + kRecordPrefixBytes, head, records);
}

}  // namespace teleop::record::detail
