#include "compression.hpp"

#include <string>

namespace teleop::record {

std::string_view compression_name(Compression c) noexcept {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

namespace detail {

bool parse_compression(std::string_view name, Compression& out) noexcept {
  if (name.empty())
    out = Compression::kNone;
  else if (name == "zstd")
    out = Compression::kZstd;
  else if (name == "lz4")
    out = Compression::kLz4;
  else
    return false;
  return true;
}

namespace {

Status lz4_error(std::size_t code) { return Status::failure(std::string("lz4: ") + LZ4F_getErrorName(code)); }
Status zstd_error(std::size_t code) { return Status::failure(std::string("zstd: ") + ZSTD_getErrorName(code)); }

}  // namespace

Status Compressor::compress(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out) {
  if (kind_ == Compression::kNone) {
    out.assign(in.begin(), in.end());
    return Status::success();
  }
  if (kind_ == Compression::kZstd) {
    if (!zstd_) zstd_.reset(ZSTD_createCCtx());
    if (!zstd_) return Status::failure("zstd: no compression context");
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compressCCtx(zstd_.get(), out.data(), out.size(), in.data(), in.size(), zstd_level_);
    if (ZSTD_isError(n)) return zstd_error(n);
    out.resize(n);
    return Status::success();
  }
  if (!lz4_) {
    LZ4F_cctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createCompressionContext(&ctx, LZ4F_VERSION)))
      return Status::failure("lz4: no compression context");
    lz4_.reset(ctx);
  }
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();  // lets a reader check the size before decoding
  out.resize(LZ4F_HEADER_SIZE_MAX + LZ4F_compressBound(in.size(), &prefs));
  const std::size_t head = LZ4F_compressBegin(lz4_.get(), out.data(), out.size(), &prefs);
  if (LZ4F_isError(head)) return lz4_error(head);
  const std::size_t body =
      LZ4F_compressUpdate(lz4_.get(), out.data() + head, out.size() - head, in.data(), in.size(), nullptr);
  if (LZ4F_isError(body)) return lz4_error(body);
  const std::size_t tail = LZ4F_compressEnd(lz4_.get(), out.data() + head + body, out.size() - head - body, nullptr);
  if (LZ4F_isError(tail)) return lz4_error(tail);
  out.resize(head + body + tail);
  return Status::success();
}

Status Decompressor::decompress(Compression kind, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                                std::vector<std::uint8_t>& out) {
  if (kind == Compression::kZstd) return zstd(in, uncompressed_size, out);
  if (kind == Compression::kLz4) return lz4(in, uncompressed_size, out);
  if (in.size() != uncompressed_size)
    return Status::failure("uncompressed chunk holds " + std::to_string(in.size()) + " bytes, declares " +
                           std::to_string(uncompressed_size));
  out.assign(in.begin(), in.end());
  return Status::success();
}

Status Decompressor::zstd(std::span<const std::uint8_t> in, std::uint64_t size, std::vector<std::uint8_t>& out) {
  // Refuse before allocating when the frame says it holds more than declared.
  const unsigned long long framed = ZSTD_getFrameContentSize(in.data(), in.size());
  if (framed == ZSTD_CONTENTSIZE_ERROR) return Status::failure("zstd: not a zstd frame");
  if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed > size)
    return Status::failure("zstd: frame holds " + std::to_string(framed) + " bytes, chunk declares " +
                           std::to_string(size));
  if (!zstd_) zstd_.reset(ZSTD_createDCtx());
  if (!zstd_) return Status::failure("zstd: no decompression context");
  out.resize(size);
  const std::size_t n = ZSTD_decompressDCtx(zstd_.get(), out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) return zstd_error(n);
  if (n != size)
    return Status::failure("zstd: decoded " + std::to_string(n) + " bytes, chunk declares " + std::to_string(size));
  return Status::success();
}

Status Decompressor::lz4(std::span<const std::uint8_t> in, std::uint64_t size, std::vector<std::uint8_t>& out) {
  if (!lz4_) {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      return Status::failure("lz4: no decompression context");
    lz4_.reset(ctx);
  }
  LZ4F_resetDecompressionContext(lz4_.get());  // a previous corrupt chunk may have left it mid-frame
  out.resize(size);
  std::size_t in_pos = 0, out_pos = 0;
  // One chunk may hold several concatenated frames; decode until the input is used up.
  while (in_pos < in.size()) {
    std::size_t dst = out.size() - out_pos, src = in.size() - in_pos;
    const std::size_t hint = LZ4F_decompress(lz4_.get(), out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(hint)) return lz4_error(hint);
    in_pos += src;
    out_pos += dst;
    if (src == 0 && dst == 0) break;  // no progress: the output is full but the frame goes on
  }
  if (in_pos != in.size()) return Status::failure("lz4: decodes to more than the chunk declares");
  if (out_pos != size)
    return Status::failure("lz4: decoded " + std::to_string(out_pos) + " bytes, chunk declares " +
                           std::to_string(size));
  return Status::success();
}

}  // namespace detail
}  // namespace teleop::record
