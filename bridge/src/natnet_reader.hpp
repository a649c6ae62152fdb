// Bounds-checked little-endian cursor shared by the NatNet parsers (frame, MODELDEF): every
// read is checked against the end, the first failure sticks, nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "teleop/bridge/natnet_types.hpp"

namespace teleop::bridge::natnet {

// Cursor over the payload; the first failure sticks, so call sites check once per item.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> d) noexcept : d_(d) {}
  template <class T>
  [[nodiscard]] bool get(T& v) noexcept {
    if (d_.size() - off_ < sizeof(T)) return fail(ParseError::kTruncated);
    std::memcpy(&v, d_.data() + off_, sizeof(T));
    off_ += sizeof(T);
    return true;
  }
  [[nodiscard]] bool skip(std::size_t n) noexcept {
    if (d_.size() - off_ < n) return fail(ParseError::kTruncated);
    off_ += n;
    return true;
  }
  [[nodiscard]] bool skip_string() noexcept {
    std::string_view s;
    return string(s);
  }
  // A NUL-terminated string, viewed in place (no copy).
  [[nodiscard]] bool string(std::string_view& s) noexcept {
    const void* nul = std::memchr(d_.data() + off_, 0, d_.size() - off_);
    if (!nul) return fail(ParseError::kUnterminatedString);
    const auto end = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - d_.data());
    s = std::string_view(reinterpret_cast<const char*>(d_.data() + off_), end - off_);
    off_ = end + 1;
    return true;
  }
  // A count must be >= 0 and its items (min_item bytes each) must fit in what is left.
  [[nodiscard]] bool count(std::int32_t& n, std::size_t min_item) noexcept {
    if (!get(n)) return false;
    if (n < 0) return fail(ParseError::kBadCount);
    if (min_item > 0 && static_cast<std::size_t>(n) > (d_.size() - off_) / min_item) return fail(ParseError::kBadCount);
    return true;
  }
  [[nodiscard]] bool fail(ParseError e) noexcept {
    if (error_ == ParseError::kOk) error_ = e;
    return false;
  }
  [[nodiscard]] std::size_t offset() const noexcept { return off_; }
  [[nodiscard]] std::size_t left() const noexcept { return d_.size() - off_; }
  [[nodiscard]] ParseError error() const noexcept { return error_; }

 private:
  std::span<const std::uint8_t> d_;
  std::size_t off_{0};
  ParseError error_{ParseError::kOk};
};

}  // namespace teleop::bridge::natnet
