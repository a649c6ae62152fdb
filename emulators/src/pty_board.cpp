#include "teleop/emulators/pty_board.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace teleop::emulators {

PtyBoard::PtyBoard(PtyBoardConfig cfg) : cfg_(std::move(cfg)) {
  open_pty();
  tpu_board_init(&board_, TPU_RESET_POWER_ON, 0, &PtyBoard::write_to_host, this);
}

PtyBoard::~PtyBoard() {
  if (master_ >= 0) ::close(master_);
  if (!cfg_.link_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(cfg_.link_path, ec);
  }
}

const std::string& PtyBoard::device_path() const noexcept { return cfg_.link_path.empty() ? slave_ : cfg_.link_path; }

void PtyBoard::open_pty() {
  termios raw{};
  ::cfmakeraw(&raw);  // no echo, no line editing, before the host configures its side
  int slave = -1;
  char name[128] = {};
  if (::openpty(&master_, &slave, name, &raw, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  }
  ::close(slave);  // the host opens it by name; until then the master sees POLLHUP
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  slave_ = name;
  attached_ = false;
  if (!cfg_.link_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(cfg_.link_path, ec);
    std::filesystem::create_symlink(slave_, cfg_.link_path);
  }
}

void PtyBoard::unplug() {
  if (master_ >= 0) ::close(master_);
  master_ = -1;
  attached_ = false;
  booted_ = false;
}

void PtyBoard::replug() {
  unplug();
  open_pty();
}

void PtyBoard::write_to_host(void* ctx, const std::uint8_t* bytes, std::size_t n) {
  auto* self = static_cast<PtyBoard*>(ctx);
  if (self->master_ < 0 || !self->attached_) return;  // nobody listening: bytes are lost
  if (self->corruptor_.armed()) {
    // Corrupt a copy (the board's frames are at most TPU_MAX_WIRE bytes): the line, not the
    // firmware's buffer, garbles them.
    std::uint8_t wire[TPU_MAX_WIRE];
    const std::size_t m = std::min(n, sizeof(wire));
    std::memcpy(wire, bytes, m);
    self->corruptor_.apply({wire, m});
    (void)!::write(self->master_, wire, m);
    return;
  }
  // A full pty buffer drops the frame, as the firmware's TX queue does.
  (void)!::write(self->master_, bytes, n);
}

void PtyBoard::reset(std::uint32_t now_ms, std::uint8_t cause) noexcept {
  // In reset and in the bootloader every pin is an input: the valve drivers are off (vented)
  // and the supply valve closes.
  std::memset(board_.channel_duty, 0, sizeof(board_.channel_duty));
  board_.supply_open = 0;
  booted_ = false;
  attach_ms_ = now_ms;
  boot_cause_ = cause;
  ++resets_;
}

void PtyBoard::inject_to_host(std::span<const std::uint8_t> bytes) {
  if (master_ >= 0) (void)!::write(master_, bytes.data(), bytes.size());
}

void PtyBoard::step(std::uint32_t now_ms) {
  if (master_ < 0) return;
  pollfd p{master_, POLLIN, 0};
  ::poll(&p, 1, 0);
  const bool attached = (p.revents & POLLHUP) == 0;
  if (attached && !attached_) {
    attach_ms_ = now_ms;  // DTR went low: the Mega resets and sits in its bootloader
    booted_ = false;
    ++resets_;
  }
  attached_ = attached;
  if (!attached_) return;
  if (!booted_) {
    std::uint8_t sink[256];
    while (::read(master_, sink, sizeof(sink)) > 0) {
    }
    if (now_ms - attach_ms_ < cfg_.boot_delay_ms) return;
    booted_ = true;
    tpu_board_init(&board_, boot_cause_, now_ms, &PtyBoard::write_to_host, this);
    boot_cause_ = TPU_RESET_EXTERNAL;
  }
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t n = ::read(master_, buf, sizeof(buf));
    if (n <= 0) break;
    corruptor_.apply({buf, static_cast<std::size_t>(n)});
    for (ssize_t i = 0; i < n; ++i) tpu_board_rx_byte(&board_, buf[i], now_ms);
  }
  if (!host_seen_ && board_.armed) {
    host_seen_ = true;
    host_seen_ms_ = now_ms;
  }
  tpu_board_poll(&board_, now_ms);
}

}  // namespace teleop::emulators
