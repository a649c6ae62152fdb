// The pneumatic unit's firmware logic (bridge/firmware/board.c) served on a pseudo-terminal,
// so the host's serial code talks to it exactly as to the Arduino: opening the slave side
// "resets" the board (as DTR does) and it says hello after a boot delay; closing the master
// is an unplug. Time is passed in (ms) so tests can run it on a simulated clock.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "board.h"

namespace teleop::sim::emulators {

struct PtyBoardConfig {
  std::string link_path;             // if set, a symlink to the slave (stable name across replugs)
  std::uint32_t boot_delay_ms{300};  // bootloader time between the host's open and HELLO
};

class PtyBoard {
 public:
  explicit PtyBoard(PtyBoardConfig cfg);  // throws std::runtime_error if no pty can be made
  ~PtyBoard();
  PtyBoard(const PtyBoard&) = delete;
  PtyBoard& operator=(const PtyBoard&) = delete;

  // Path the host opens: link_path if configured, else the slave device.
  [[nodiscard]] const std::string& device_path() const noexcept;
  [[nodiscard]] const std::string& slave_path() const noexcept { return slave_; }

  // Moves bytes, emulates the reset on open, runs the board logic for time now_ms.
  void step(std::uint32_t now_ms);

  // Unplug: the master closes (the host sees POLLHUP/EIO). Replug: a fresh pty and link.
  void unplug();
  void replug();

  // Bytes straight to the host, bypassing the board (line noise for tests).
  void inject_to_host(std::span<const std::uint8_t> bytes);

  [[nodiscard]] tpu_board& board() noexcept { return board_; }
  [[nodiscard]] bool host_attached() const noexcept { return attached_; }
  [[nodiscard]] bool booted() const noexcept { return booted_; }
  [[nodiscard]] std::uint32_t resets() const noexcept { return resets_; }

 private:
  static void write_to_host(void* ctx, const std::uint8_t* bytes, std::size_t n);
  void open_pty();

  PtyBoardConfig cfg_;
  int master_{-1};
  std::string slave_;
  tpu_board board_{};
  bool attached_{false};
  bool booted_{false};
  std::uint32_t attach_ms_{0};
  std::uint32_t resets_{0};
};

}  // namespace teleop::sim::emulators
