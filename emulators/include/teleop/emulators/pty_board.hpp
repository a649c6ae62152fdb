// The pneumatic unit's firmware logic (bridge/firmware/board.c) served on a pseudo-terminal,
// so the host's serial code talks to it exactly as to the Arduino: opening the slave side
// "resets" the board (as DTR does) and it says hello after a boot delay; closing the master
// is an unplug. Time is passed in (ms) so tests can run it on a simulated clock.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "board.h"
#include "teleop/emulators/fault_schedule.hpp"

namespace teleop::emulators {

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

  // Fault injection (fault_schedule.hpp). A reboot of the firmware at now_ms without the host
  // reopening the port (watchdog, brown-out, reset button): the outputs drop at once (valves
  // de-energised), the board is silent and drops what it receives for the boot delay, then
  // starts from scratch and says HELLO with `cause` (TPU_RESET_*).
  void reset(std::uint32_t now_ms, std::uint8_t cause) noexcept;
  // From now on each byte in either direction has one bit flipped with probability p (seeded).
  void corrupt(double probability, std::uint64_t seed) noexcept { corruptor_.arm(probability, seed); }
  [[nodiscard]] const ByteCorruptor& corruptor() const noexcept { return corruptor_; }
  // The board's clock (ms) at the first valid frame from the host since start, if any.
  [[nodiscard]] bool host_seen() const noexcept { return host_seen_; }
  [[nodiscard]] std::uint32_t host_seen_ms() const noexcept { return host_seen_ms_; }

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
  std::uint8_t boot_cause_{TPU_RESET_EXTERNAL};  // what the next boot reports: DTR unless reset() said otherwise
  ByteCorruptor corruptor_;
  bool host_seen_{false};
  std::uint32_t host_seen_ms_{0};
};

}  // namespace teleop::emulators
