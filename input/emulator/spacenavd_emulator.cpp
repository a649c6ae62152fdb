#include "teleop/input/spacenavd_emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace teleop::input {

namespace {

// spacenavd's wire constants (its proto.h): requests carry REQ_TAG in the high bits.
constexpr std::int32_t kReqTag = 0x7faa0000;
constexpr std::int32_t kReqChangeProto = 0x5500;
constexpr int kMaxProto = 1;
enum : int { kUevMotion = 0, kUevPress = 1, kUevRelease = 2, kUevDev = 3 };
enum : unsigned { kMaskMotion = 0x01, kMaskButton = 0x02, kMaskDev = 0x04 };
enum : int {
  kReqSetName = 0x1000,
  kReqSetSens,
  kReqGetSens,
  kReqSetEvmask,
  kReqGetEvmask,
  kReqDevName = 0x2000,
  kReqDevPath,
  kReqDevNaxes,
  kReqDevNbuttons,
  kReqDevUsbid,
  kReqDevType
};
constexpr int kDevSpaceNavigator = 0x206;  // DEV_SNAV
constexpr const char* kDevName = "3Dconnexion SpaceNavigator (teleop emulator)";

void write_all(int fd, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  while (n > 0) {
    const ssize_t k = ::send(fd, b, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return;  // the client went away; its read side notices
    b += k;
    n -= static_cast<std::size_t>(k);
  }
}

}  // namespace

SpacenavdEmulator::SpacenavdEmulator(std::string socket_path, int max_protocol)
    : path_(std::move(socket_path)), max_proto_(max_protocol) {
  sockaddr_un addr{};
  if (path_.size() >= sizeof addr.sun_path)
    throw std::runtime_error("spacenavd emulator: socket path too long: " + path_);
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("spacenavd emulator: socket: ") + std::strerror(errno));
  ::unlink(path_.c_str());
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0 || ::listen(listen_fd_, 8) < 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    throw std::runtime_error("spacenavd emulator: " + path_ + ": " + why);
  }
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) < 0) throw std::runtime_error("spacenavd emulator: pipe failed");
  thread_ = std::thread([this] { run(); });
}

SpacenavdEmulator::~SpacenavdEmulator() {
  stop_ = true;
  const char c = 0;
  (void)!::write(wake_[1], &c, 1);
  thread_.join();
  drop_clients();
  ::close(listen_fd_);
  ::close(wake_[0]);
  ::close(wake_[1]);
  ::unlink(path_.c_str());
}

void SpacenavdEmulator::run() {
  std::vector<pollfd> fds;
  while (!stop_) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_[0], POLLIN, 0});
    {
      std::lock_guard<std::mutex> lk(mu_);
      for (const Client& c : clients_) fds.push_back({c.fd, POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), 100) <= 0) continue;
    if (fds[1].revents & POLLIN) {
      char b[16];
      while (::read(wake_[0], b, sizeof b) > 0) {
      }
    }
    std::lock_guard<std::mutex> lk(mu_);
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      for (Client& c : clients_)
        if (c.fd == fds[i].fd) serve(c);
    }
    std::erase_if(clients_, [](const Client& c) { return c.fd < 0; });
    if (fds[0].revents & POLLIN) {
      const int s = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (s >= 0) clients_.push_back(Client{s, 0, false, 0, {}});
    }
  }
}

void SpacenavdEmulator::serve(Client& c) {
  unsigned char in[256];
  const ssize_t k = ::recv(c.fd, in, sizeof in, MSG_DONTWAIT);
  if (k == 0 || (k < 0 && errno != EAGAIN && errno != EINTR)) {
    ::close(c.fd);
    c.fd = -1;
    return;
  }
  if (k < 0) return;
  c.buf.insert(c.buf.end(), in, in + k);
  for (;;) {
    if (c.proto == 0) {
      // v0: a bare 4-byte word, either the protocol change request or a float sensitivity.
      if (c.buf.size() < 4) return;
      std::int32_t msg = 0;
      std::memcpy(&msg, c.buf.data(), 4);
      c.buf.erase(c.buf.begin(), c.buf.begin() + 4);
      if ((msg & static_cast<std::int32_t>(0xffffff00)) == (kReqTag | kReqChangeProto) && max_proto_ > 0) {
        int v = msg & 0xff;
        if (v > std::min(max_proto_, kMaxProto)) {
          v = std::min(max_proto_, kMaxProto);
          msg = kReqTag | kReqChangeProto | v;
        }
        write_all(c.fd, &msg, sizeof msg);
        c.proto = v;
        c.handshaken = v > 0;
        c.evmask = kMaskMotion | kMaskButton | kMaskDev;  // spacenavd's default for v1 clients
      } else if (c.evmask == 0) {
        c.evmask = kMaskMotion | kMaskButton;  // an old client: sensitivity ignored, events on
      }
      continue;
    }
    if (c.buf.size() < 32) return;
    std::array<int, 8> rr{};
    std::memcpy(rr.data(), c.buf.data(), 32);
    c.buf.erase(c.buf.begin(), c.buf.begin() + 32);
    switch (rr[0] & 0xffff) {
      case kReqSetName: {
        char name[25] = {};
        std::memcpy(name, &rr[1], 24);
        last_name_ = name;
        break;  // spacenavd does not answer SET_NAME
      }
      case kReqSetSens:
        answer(c, rr, 0);
        break;
      case kReqGetSens: {
        const float one = 1.0f;
        std::memcpy(&rr[1], &one, 4);
        answer(c, rr, 0);
        break;
      }
      case kReqSetEvmask:
        c.evmask = static_cast<unsigned>(rr[1]);
        answer(c, rr, 0);
        break;
      case kReqGetEvmask:
        rr[1] = static_cast<int>(c.evmask);
        answer(c, rr, 0);
        break;
      case kReqDevNaxes:
        rr[1] = 6;
        answer(c, rr, 0);
        break;
      case kReqDevNbuttons:
        rr[1] = 2;
        answer(c, rr, 0);
        break;
      case kReqDevType:
        rr[1] = kDevSpaceNavigator;
        answer(c, rr, 0);
        break;
      case kReqDevUsbid:
        rr[1] = 0x046d;
        rr[2] = 0xc626;
        answer(c, rr, 0);
        break;
      case kReqDevName:
      case kReqDevPath: {
        const std::size_t n = std::strlen(kDevName);
        rr[1] = static_cast<int>(n);
        answer(c, rr, 0);
        write_all(c.fd, kDevName, n);
        break;
      }
      default:
        answer(c, rr, -1);
    }
  }
}

void SpacenavdEmulator::answer(Client& c, std::array<int, 8> rr, int status) {
  rr[7] = status;  // data[6]: the status word of every response
  write_all(c.fd, rr.data(), 32);
}

void SpacenavdEmulator::send_event(const std::array<int, 8>& data, unsigned mask_bit) {
  std::lock_guard<std::mutex> lk(mu_);
  for (Client& c : clients_)
    if (c.fd >= 0 && (c.evmask & mask_bit)) write_all(c.fd, data.data(), 32);
}

void SpacenavdEmulator::motion(const std::array<int, 6>& v, int period_ms) {
  send_event({kUevMotion, v[0], v[1], v[2], v[3], v[4], v[5], period_ms}, kMaskMotion);
}

void SpacenavdEmulator::button(int bnum, bool press) {
  send_event({press ? kUevPress : kUevRelease, bnum, 0, 0, 0, 0, 0, 0}, kMaskButton);
}

void SpacenavdEmulator::device(bool added) {
  send_event({kUevDev, added ? 0 : 1, 0, kDevSpaceNavigator, 0x046d, 0xc626, 0, 0}, kMaskDev);
}

void SpacenavdEmulator::drop_clients() {
  std::lock_guard<std::mutex> lk(mu_);
  for (Client& c : clients_)
    if (c.fd >= 0) ::close(c.fd), c.fd = -1;
  clients_.clear();
}

int SpacenavdEmulator::clients() const {
  std::lock_guard<std::mutex> lk(mu_);
  int n = 0;
  for (const Client& c : clients_) n += c.fd >= 0 && c.handshaken ? 1 : 0;
  return n;
}

std::string SpacenavdEmulator::last_client_name() const {
  std::lock_guard<std::mutex> lk(mu_);
  return last_name_;
}

}  // namespace teleop::input
