// Bounds-checked little-endian parsing of one record's content, the mirror of
// ByteWriter. Every read checks the bytes left first and, on failure, remembers the file
// offset of the field that did not fit, so a malformed (or fuzzed) file ends in an
// error message instead of a wild read.
#pragma once

#include <concepts>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace teleop::record::detail {

class ByteCursor {
 public:
  // base_offset: where bytes[0] sits in the file, for error messages.
  ByteCursor(std::span<const std::uint8_t> bytes, std::uint64_t base_offset) : b_(bytes), base_(base_offset) {}

  template <std::unsigned_integral T>
  [[nodiscard]] bool get(T& v) {
    if (!need(sizeof(T), "integer")) return false;
    std::uint64_t x = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) x |= static_cast<std::uint64_t>(b_[pos_ + i]) << (8 * i);
    v = static_cast<T>(x);
    pos_ += sizeof(T);
    return true;
  }
  [[nodiscard]] bool get(std::string& s) {
    std::span<const std::uint8_t> raw;
    if (!prefixed(raw)) return false;
    s.assign(reinterpret_cast<const char*>(raw.data()), raw.size());
    return true;
  }
  [[nodiscard]] bool get(std::vector<std::uint8_t>& b) {
    std::span<const std::uint8_t> raw;
    if (!prefixed(raw)) return false;
    b.assign(raw.begin(), raw.end());
    return true;
  }
  template <class K, class V>
  [[nodiscard]] bool get(std::map<K, V>& m) {
    m.clear();
    return pairs<K, V>([&](K&& k, V&& v) { m[std::move(k)] = std::move(v); });
  }
  template <class A, class B>
  [[nodiscard]] bool get(std::vector<std::pair<A, B>>& a) {
    a.clear();
    return pairs<A, B>([&](A&& x, B&& y) { a.emplace_back(std::move(x), std::move(y)); });
  }
  // A record's fields in order (see fields() in record_codec.hpp).
  template <class... F>
  [[nodiscard]] bool get_all(const std::tuple<F&...>& fields) {
    return std::apply([this](auto&... f) { return (get(f) && ...); }, fields);
  }

  [[nodiscard]] bool bytes(std::uint64_t n, std::span<const std::uint8_t>& out, const char* what = "field") {
    if (!need(n, what)) return false;
    out = b_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return true;
  }

  [[nodiscard]] std::size_t remaining() const { return b_.size() - pos_; }
  [[nodiscard]] std::uint64_t offset() const { return base_ + pos_; }
  [[nodiscard]] std::span<const std::uint8_t> rest() const { return b_.subspan(pos_); }
  // "byte N: <what>" for the first field that failed.
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  // uint32-length-prefixed bytes; an error names the length field.
  bool prefixed(std::span<const std::uint8_t>& out) {
    const std::uint64_t at = offset();
    std::uint32_t n = 0;
    if (!get(n)) return false;
    if (n > remaining()) {
      error_ = "byte " + std::to_string(at) + ": length " + std::to_string(n) + " runs past the end of its record (" +
               std::to_string(remaining()) + " bytes left)";
      return false;
    }
    return bytes(n, out);
  }
  // The entries of a Map or Array, parsed from a sub-cursor so none can read past it.
  template <class A, class B, class Add>
  bool pairs(Add add) {
    std::span<const std::uint8_t> raw;
    const std::uint64_t at = offset();
    if (!prefixed(raw)) return false;
    ByteCursor sub(raw, at + 4);
    while (sub.remaining() > 0) {
      A a{};
      B b{};
      if (!sub.get(a) || !sub.get(b)) {
        error_ = sub.error_;
        return false;
      }
      add(std::move(a), std::move(b));
    }
    return true;
  }

  bool need(std::uint64_t n, const char* what) {
    if (n <= remaining()) return true;
    error_ = "byte " + std::to_string(offset()) + ": " + what + " of " + std::to_string(n) +
             " bytes runs past the end of its record (" + std::to_string(remaining()) + " left)";
    return false;
  }

  std::span<const std::uint8_t> b_;
  std::uint64_t base_;
  std::size_t pos_ = 0;
  std::string error_;
};

}  // namespace teleop::record::detail
