// Chunk compression over Debian's libzstd and liblz4. The codec contexts are created
// once per writer or reader and reused, so a long recording does not allocate
// compressor state per chunk.
#pragma once

#include <lz4frame.h>
#include <zstd.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "teleop/record/mcap_types.hpp"
#include "teleop/record/status.hpp"

namespace teleop::record::detail {

// Parses a chunk's compression string; false for one this library cannot decode.
[[nodiscard]] bool parse_compression(std::string_view name, Compression& out) noexcept;

class Compressor {
 public:
  // zstd_level: 1 (fast) .. 19 (small); LZ4 uses its default fast mode.
  Compressor(Compression kind, int zstd_level) : kind_(kind), zstd_level_(zstd_level) {}

  [[nodiscard]] Compression kind() const noexcept { return kind_; }
  // Replaces `out` with the compressed form of `in` (a copy for kNone).
  Status compress(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out);

 private:
  Compression kind_;
  int zstd_level_;
  std::unique_ptr<ZSTD_CCtx, std::size_t (*)(ZSTD_CCtx*)> zstd_{nullptr, ZSTD_freeCCtx};
  std::unique_ptr<LZ4F_cctx, LZ4F_errorCode_t (*)(LZ4F_cctx*)> lz4_{nullptr, LZ4F_freeCompressionContext};
};

class Decompressor {
 public:
  // Replaces `out` with exactly `uncompressed_size` bytes decoded from `in`; fails when
  // the stream is corrupt or decodes to any other size (a chunk's declared size is part
  // of what a reader checks).
  Status decompress(Compression kind, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                    std::vector<std::uint8_t>& out);

 private:
  Status zstd(std::span<const std::uint8_t> in, std::uint64_t size, std::vector<std::uint8_t>& out);
  Status lz4(std::span<const std::uint8_t> in, std::uint64_t size, std::vector<std::uint8_t>& out);

  std::unique_ptr<ZSTD_DCtx, std::size_t (*)(ZSTD_DCtx*)> zstd_{nullptr, ZSTD_freeDCtx};
  std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> lz4_{nullptr, LZ4F_freeDecompressionContext};
};

}  // namespace teleop::record::detail
