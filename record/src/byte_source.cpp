#include "byte_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "record_codec.hpp"

namespace teleop::record::detail {

Status ByteSource::read(std::uint64_t offset, std::uint64_t n, std::vector<std::uint8_t>& out) {
  if (offset > size_ || n > size_ - offset)
    return Status::failure(at_byte(offset, "reading " + std::to_string(n) + " bytes runs past the end of the file (" +
                                               std::to_string(size_) + " bytes)"));
  out.resize(static_cast<std::size_t>(n));
  return n == 0 ? Status::success() : read_raw(offset, out.data(), n);
}

namespace {

class FileSource final : public ByteSource {
 public:
  FileSource(int fd, std::uint64_t size, std::string path) : ByteSource(size), fd_(fd), path_(std::move(path)) {}
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

 protected:
  Status read_raw(std::uint64_t offset, std::uint8_t* out, std::uint64_t n) override {
    while (n > 0) {
      const ssize_t got = ::pread(fd_, out, static_cast<std::size_t>(n), static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) return Status::failure(at_byte(offset, path_ + ": read failed: " + std::strerror(errno)));
      if (got == 0) return Status::failure(at_byte(offset, path_ + ": file shrank while being read"));
      out += got;
      offset += static_cast<std::uint64_t>(got);
      n -= static_cast<std::uint64_t>(got);
    }
    return Status::success();
  }

 private:
  int fd_;
  std::string path_;
};

class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::span<const std::uint8_t> bytes) : ByteSource(bytes.size()), bytes_(bytes) {}

 protected:
  Status read_raw(std::uint64_t offset, std::uint8_t* out, std::uint64_t n) override {
    std::memcpy(out, bytes_.data() + offset, static_cast<std::size_t>(n));
    return Status::success();
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

}  // namespace

Result<std::unique_ptr<ByteSource>> open_file_source(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {nullptr, Status::failure(path + ": cannot open: " + std::strerror(errno))};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return {nullptr, Status::failure(path + ": not a regular file")};
  }
  return {std::make_unique<FileSource>(fd, static_cast<std::uint64_t>(st.st_size), path), Status::success()};
}

std::unique_ptr<ByteSource> memory_source(std::span<const std::uint8_t> bytes) {
  return std::make_unique<MemorySource>(bytes);
}

}  // namespace teleop::record::detail
