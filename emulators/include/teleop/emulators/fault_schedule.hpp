// Faults the pneumatic emulator injects at chosen session times (`--fault KIND@T_S[:ARG]`), so
// the follower's reaction to a misbehaving rig can be tested (docs/faults.md, "The hardware
// path"). Parsed once at start-up (allocates, clear errors); the 1 kHz loop only asks which
// faults fall due, which touches no heap and takes no lock.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/bridge/natnet_version.hpp"

namespace teleop::emulators {

enum class FaultKind : std::uint8_t {
  kBoardReset,     // the board reboots: outputs vented, silent for its boot delay, then HELLO
  kValveStuck,     // one valve keeps the duty it has at T and ignores every command after
  kSerialCorrupt,  // from T on each serial byte, both directions, has one bit flipped with probability P
  kMocapDrop,      // no NatNet frames for D seconds (frame numbers still advance, as Motive's)
  kMarkerSwap,     // two labelled markers exchange their ids from T on (a mislabelled Motive asset)
  kNatNetVersion,  // the server streams (and announces) another NatNet version from T on
};

[[nodiscard]] const char* to_string(FaultKind k) noexcept;

struct Fault {
  FaultKind kind{FaultKind::kBoardReset};
  double at_s{0};  // seconds after the schedule's anchor (see FaultClock)
  // board_reset: the MCUSR bits the rebooted firmware reports (TPU_RESET_*).
  std::uint8_t reset_cause{0};
  // valve_stuck: the segment, and the compartment (0 = A, 1 = B, -1 = whichever is driven at T).
  int segment{0};
  int compartment{-1};
  double probability{0};              // serial_corrupt
  double duration_s{0};               // mocap_drop
  int marker_a{6}, marker_b{7};       // marker_swap: indices into the frame's labelled markers
  bridge::natnet::Version version{};  // natnet_version
};

// Parses one `KIND@T_S[:ARG]`. Kinds and arguments:
//   board_reset[:watchdog|brown_out|external|power_on]   (default watchdog)
//   valve_stuck[:SEG[:a|b]]                               (default segment 0, the compartment driven at T)
//   serial_corrupt:P                                      (0 < P <= 1, per byte)
//   mocap_drop:D                                          (D > 0 seconds)
//   marker_swap[:I,J]                                     (default 6,7: the tip cluster's two markers)
//   natnet_version:M.m                                    (3.0, 3.1, 4.0 or 4.1)
// On error returns nullopt and sets `error` to "--fault 'TEXT': why".
[[nodiscard]] std::optional<Fault> parse_fault(std::string_view text, std::string& error);

// The help text for --fault (the list above, for the CLI).
[[nodiscard]] const char* fault_help() noexcept;

// What T is measured from.
enum class FaultClock : std::uint8_t {
  kHost,   // the first valid frame from the host (its CONFIGURE after the board's HELLO)
  kStart,  // the emulator's start
};

class FaultSchedule {
 public:
  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<Fault> faults);  // sorted by time here, once

  [[nodiscard]] bool empty() const noexcept { return faults_.empty(); }
  [[nodiscard]] std::span<const Fault> faults() const noexcept { return faults_; }

  // The faults whose time has come since the last call (t_s since the anchor), in time order.
  // No allocation: a view into the sorted list.
  [[nodiscard]] std::span<const Fault> due(double t_s) noexcept;

 private:
  std::vector<Fault> faults_;
  std::size_t next_{0};
};

// A reproducible per-byte bit flipper (splitmix64), for serial_corrupt. No allocation.
class ByteCorruptor {
 public:
  void arm(double probability, std::uint64_t seed) noexcept;
  [[nodiscard]] bool armed() const noexcept { return threshold_ != 0; }
  // Flips one random bit of each byte with the configured probability; returns how many flipped.
  std::uint32_t apply(std::span<std::uint8_t> bytes) noexcept;
  [[nodiscard]] std::uint64_t bytes_seen() const noexcept { return seen_; }
  [[nodiscard]] std::uint64_t bytes_flipped() const noexcept { return flipped_; }

 private:
  std::uint64_t next() noexcept;
  std::uint64_t state_{0};
  std::uint64_t threshold_{0};  // a draw below this flips (probability * 2^64)
  std::uint64_t seen_{0}, flipped_{0};
};

}  // namespace teleop::emulators
