// Turns a Chunk record into its checked, decompressed records: used by the scan (which
// has the record's content already) and by the message cursor (which has its offset).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "byte_source.hpp"
#include "compression.hpp"
#include "record_codec.hpp"

namespace teleop::record::detail {

class ChunkLoader {
 public:
  explicit ChunkLoader(std::uint64_t max_chunk_bytes) : max_bytes_(max_chunk_bytes) {}

  // `content`: the record's content, which starts at byte `content_offset` of the file.
  Status decode(std::span<const std::uint8_t> content, std::uint64_t content_offset, ChunkHead& head,
                std::vector<std::uint8_t>& records);
  // Reads the Chunk record [offset, offset + length) and decodes it.
  Status load(ByteSource& src, std::uint64_t offset, std::uint64_t length, ChunkHead& head,
              std::vector<std::uint8_t>& records);

 private:
  std::uint64_t max_bytes_;
  Decompressor decompressor_;
  std::vector<std::uint8_t> raw_;
};

}  // namespace teleop::record::detail
