// CRC-32 as MCAP uses it (the zlib / IEEE 802.3 polynomial, reflected, 0xEDB88320),
// incremental so the writer can checksum the data section as it streams out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace teleop::record {

class Crc32 {
 public:
  void update(std::span<const std::uint8_t> bytes) noexcept;
  [[nodiscard]] std::uint32_t value() const noexcept { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace teleop::record
