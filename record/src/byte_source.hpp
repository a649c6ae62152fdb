// Random access to the bytes of a recording, from a file (pread: a file that shrinks
// under the reader gives an I/O error, not a SIGBUS as a mapping would) or from memory.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "teleop/record/status.hpp"

namespace teleop::record::detail {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  [[nodiscard]] std::uint64_t size() const { return size_; }
  // Replaces `out` with bytes [offset, offset + n); fails when they are not all there.
  Status read(std::uint64_t offset, std::uint64_t n, std::vector<std::uint8_t>& out);

 protected:
  explicit ByteSource(std::uint64_t size) : size_(size) {}
  virtual Status read_raw(std::uint64_t offset, std::uint8_t* out, std::uint64_t n) = 0;

 private:
  std::uint64_t size_;
};

Result<std::unique_ptr<ByteSource>> open_file_source(const std::string& path);
std::unique_ptr<ByteSource> memory_source(std::span<const std::uint8_t> bytes);

}  // namespace teleop::record::detail
