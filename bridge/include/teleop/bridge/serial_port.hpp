// Linux serial line in raw mode for the pneumatic unit: exclusive, non-blocking, every wait
// bounded by a poll() deadline, partial writes retried, hang-up/EIO reported as unplugged.
// open() may allocate (start-up or reconnect); read_some()/write_all() do not.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace teleop::bridge {

using Clock = std::chrono::steady_clock;

enum class IoStatus : std::uint8_t {
  kOk,
  kTimeout,    // deadline passed before anything (or everything) was transferred
  kUnplugged,  // POLLHUP/POLLERR/EIO/ENXIO or EOF: the device went away
  kClosed,     // the port is not open
  kError,      // any other errno (see last_errno())
};

[[nodiscard]] const char* to_string(IoStatus s) noexcept;

struct IoResult {
  IoStatus status{IoStatus::kOk};
  std::size_t bytes{0};
};

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;

  // Opens path with O_NONBLOCK|O_NOCTTY|O_CLOEXEC, TIOCEXCL, raw 8N1 at baud. kOk or kError.
  [[nodiscard]] IoStatus open(const std::string& path, int baud);
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] int last_errno() const noexcept { return errno_; }

  // Writes every byte before the deadline (retrying partial writes); kTimeout reports the
  // number written so far.
  [[nodiscard]] IoResult write_all(std::span<const std::uint8_t> bytes, Clock::time_point deadline) noexcept;

  // Reads what is available, waiting until the deadline for the first byte.
  [[nodiscard]] IoResult read_some(std::span<std::uint8_t> buf, Clock::time_point deadline) noexcept;

  // Discards unread input (stale bytes from before a reset).
  void flush_input() noexcept;

 private:
  int fd_{-1};
  int errno_{0};
};

}  // namespace teleop::bridge
