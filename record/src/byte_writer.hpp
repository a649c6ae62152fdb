// Little-endian serialisation into a growing buffer, one put() per field type of the
// spec (fixed-width integers, String, Bytes, Map, Array of tuples), with record framing:
// begin() writes the opcode and a length placeholder, end() patches the length in.
#pragma once

#include <concepts>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "teleop/record/mcap_types.hpp"

namespace teleop::record::detail {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  template <std::unsigned_integral T>
  void put(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void put(const std::string& s) {  // String: uint32 length, then UTF-8
    put(static_cast<std::uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void put(const std::vector<std::uint8_t>& b) {  // uint32-length-prefixed Bytes
    put(static_cast<std::uint32_t>(b.size()));
    raw(b);
  }
  // Map<K, V> and Array<Tuple<A, B>> share a form: a uint32 byte length, then the pairs.
  template <class K, class V>
  void put(const std::map<K, V>& m) {
    pairs(m);
  }
  template <class A, class B>
  void put(const std::vector<std::pair<A, B>>& a) {
    pairs(a);
  }
  // A record's fields in order (see fields() in record_codec.hpp).
  template <class... F>
  void put_all(const std::tuple<F&...>& fields) {
    std::apply([this](const auto&... f) { (put(f), ...); }, fields);
  }
  void raw(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }

  // Starts a record; returns the position end() needs.
  [[nodiscard]] std::size_t begin(Opcode op) {
    put(static_cast<std::uint8_t>(op));
    const std::size_t at = out_.size();
    put(std::uint64_t{0});
    return at;
  }
  void end(std::size_t at) { patch<std::uint64_t>(at, out_.size() - at - 8); }

  [[nodiscard]] std::size_t size() const { return out_.size(); }

 private:
  template <class Seq>
  void pairs(const Seq& s) {
    const std::size_t at = out_.size();
    put(std::uint32_t{0});
    for (const auto& [a, b] : s) {
      put(a);
      put(b);
    }
    patch<std::uint32_t>(at, out_.size() - at - 4);
  }
  template <class T>
  void patch(std::size_t at, std::uint64_t v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) out_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }

  std::vector<std::uint8_t>& out_;
};

}  // namespace teleop::record::detail
