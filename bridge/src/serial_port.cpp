#include "teleop/bridge/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

namespace teleop::bridge {

const char* to_string(IoStatus s) noexcept {
  switch (s) {
    case IoStatus::kOk:
      return "ok";
    case IoStatus::kTimeout:
      return "timeout";
    case IoStatus::kUnplugged:
      return "unplugged";
    case IoStatus::kClosed:
      return "closed";
    case IoStatus::kError:
      return "error";
  }
  return "?";
}

namespace {

speed_t to_speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 1000000:
      return B1000000;
    default:
      return 0;
  }
}

bool is_unplug_errno(int e) { return e == EIO || e == ENXIO || e == ENODEV || e == EPIPE; }

int ms_until(Clock::time_point deadline) {
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
  if (left <= 0) return 0;
  return left > 60000 ? 60000 : static_cast<int>(left);
}

}  // namespace

SerialPort::~SerialPort() { close(); }

SerialPort::SerialPort(SerialPort&& other) noexcept : fd_(std::exchange(other.fd_, -1)), errno_(other.errno_) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    errno_ = other.errno_;
  }
  return *this;
}

IoStatus SerialPort::open(const std::string& path, int baud) {
  close();
  const speed_t speed = to_speed(baud);
  if (speed == 0) {
    errno_ = EINVAL;
    return IoStatus::kError;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    errno_ = errno;
    return IoStatus::kError;
  }
  // Exclusive: a second program writing duties to the valves is never what anyone wants.
  if (::ioctl(fd, TIOCEXCL) != 0) {
    errno_ = errno;
    ::close(fd);
    return IoStatus::kError;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    errno_ = errno;
    ::close(fd);
    return IoStatus::kError;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;  // reads never block: poll() owns every wait
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    errno_ = errno;
    ::close(fd);
    return IoStatus::kError;
  }
  fd_ = fd;
  errno_ = 0;
  return IoStatus::kOk;
}

void SerialPort::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void SerialPort::flush_input() noexcept {
  if (fd_ >= 0) ::tcflush(fd_, TCIFLUSH);
}

IoResult SerialPort::write_all(std::span<const std::uint8_t> bytes, Clock::time_point deadline) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0};
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      errno_ = errno;
      return {is_unplug_errno(errno) ? IoStatus::kUnplugged : IoStatus::kError, done};
    }
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, ms_until(deadline));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      errno_ = errno;
      return {IoStatus::kError, done};
    }
    if (r == 0) return {IoStatus::kTimeout, done};
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return {IoStatus::kUnplugged, done};
  }
  return {IoStatus::kOk, done};
}

IoResult SerialPort::read_some(std::span<std::uint8_t> buf, Clock::time_point deadline) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0};
  short last_revents = 0;
  int empty_wakeups = 0;
  for (;;) {
    const ssize_t n = ::read(fd_, buf.data(), buf.size());
    if (n > 0) return {IoStatus::kOk, static_cast<std::size_t>(n)};
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      errno_ = errno;
      return {is_unplug_errno(errno) ? IoStatus::kUnplugged : IoStatus::kError, 0};
    }
    // Nothing read although poll() said readable: with a hang-up that is end of file.
    if (last_revents & (POLLHUP | POLLERR | POLLNVAL)) return {IoStatus::kUnplugged, 0};
    if ((last_revents & POLLIN) && ++empty_wakeups > 16) return {IoStatus::kUnplugged, 0};
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, ms_until(deadline));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      errno_ = errno;
      return {IoStatus::kError, 0};
    }
    if (r == 0) return {IoStatus::kTimeout, 0};
    last_revents = p.revents;  // read first: a hang-up may leave bytes to drain
  }
}

}  // namespace teleop::bridge
