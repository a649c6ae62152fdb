// Little-endian byte builder for hand-made NatNet packets in the tests, and the versions they use.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "teleop/bridge/natnet_version.hpp"

namespace teleop::bridge::testing {

inline constexpr natnet::Version k30{3, 0, 0, 0};
inline constexpr natnet::Version k31{3, 1, 0, 0};
inline constexpr natnet::Version k40{4, 0, 0, 0};
inline constexpr natnet::Version k41{4, 1, 0, 0};

struct Bytes {
  std::vector<std::uint8_t> b;
  template <class T>
  Bytes& put(T v) {
    std::uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, &v, sizeof(T));
    b.insert(b.end(), tmp, tmp + sizeof(T));
    return *this;
  }
  Bytes& i16(std::int16_t v) { return put(v); }
  Bytes& u16(std::uint16_t v) { return put(v); }
  Bytes& i32(std::int32_t v) { return put(v); }
  Bytes& u32(std::uint32_t v) { return put(v); }
  Bytes& u64(std::uint64_t v) { return put(v); }
  Bytes& f32(float v) { return put(v); }
  Bytes& f64(double v) { return put(v); }
  Bytes& str(const std::string& s) {
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
    return *this;
  }
  Bytes& raw(const std::vector<std::uint8_t>& v) {
    b.insert(b.end(), v.begin(), v.end());
    return *this;
  }
  std::size_t size() const { return b.size(); }
};

}  // namespace teleop::bridge::testing
