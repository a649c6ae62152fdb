// Host side of the pneumatic unit: a non-blocking state machine over SerialPort that
// waits for the board's hello after the open-induced reset, configures it, streams duties,
// keeps the board's watchdog fed, and reopens the port after an unplug. service() and the
// senders never allocate; the supervisor decides on faults (the link only reports them).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "teleop/bridge/protocol.hpp"
#include "teleop/bridge/serial_port.hpp"

namespace teleop::bridge {

struct PneumaticConfig {
  std::string device;  // e.g. /dev/ttyACM0 or an emulator's pty link
  int baud{115200};
  tpu_configure board{100, 200, 1450, TPU_DUTY_FULL, 1000, 3};  // see PROTOCOL.md CONFIGURE
  std::chrono::milliseconds hello_timeout{3000};                // Mega bootloader takes ~1-2 s after DTR
  std::chrono::milliseconds get_hello_after{1500};              // ask explicitly if no hello came by then
  std::chrono::milliseconds ack_timeout{250};
  std::chrono::milliseconds reopen_interval{500};
  std::chrono::milliseconds heartbeat_interval{50};  // well inside the board's watchdog
  std::chrono::milliseconds write_timeout{5};
};

enum class LinkState : std::uint8_t {
  kDisconnected,   // port closed; reopened every reopen_interval
  kAwaitingHello,  // port open, waiting for the board to finish its reset
  kConfiguring,    // CONFIGURE sent, waiting for its ACK
  kReady,          // duties accepted (unless the board reports a fault)
  kRejected,       // the board NACKed our CONFIGURE: configuration error, no retry
};

[[nodiscard]] const char* to_string(LinkState s) noexcept;

enum class LinkError : std::uint8_t { kOk, kNotReady, kInvalid, kTimeout, kUnplugged, kIo };

struct LinkTelemetry {
  bool valid{false};
  Clock::time_point received{};
  std::uint32_t board_ms{0};
  std::uint16_t last_applied_seq{0};
  std::uint16_t fault_bits{0};
  std::uint16_t board_crc_errors{0};
  std::uint16_t board_frame_errors{0};
  std::uint8_t segments{0};
  std::array<double, TPU_MAX_SEGMENTS> duty{};              // applied, signed, [-1, 1]
  std::array<double, 2 * TPU_MAX_SEGMENTS> pressure_kpa{};  // [2i] A, [2i+1] B
};

struct LinkStats {
  std::uint32_t frames_rx{0};
  std::uint32_t crc_errors{0};      // host side: frames from the board with a bad CRC
  std::uint32_t framing_errors{0};  // COBS/overflow/short
  std::uint32_t parse_errors{0};
  std::uint32_t nacks{0};
  std::uint32_t hellos{0};
  std::uint32_t unexpected_resets{0};  // hello while configured
  std::uint32_t unplugs{0};
  std::uint32_t opens{0};
  std::uint32_t write_timeouts{0};
  tpu_ack last_nack{};
};

class PneumaticLink {
 public:
  explicit PneumaticLink(PneumaticConfig cfg);

  // Runs the state machine: reads every byte available (waiting at most `wait` for the
  // first), handles frames, sends hello requests, configuration and heartbeats.
  void service(Clock::time_point now, std::chrono::milliseconds wait = std::chrono::milliseconds{0});

  // Start-up helper: service() until kReady or the deadline. True when ready.
  [[nodiscard]] bool connect(Clock::time_point deadline);

  // Signed duty per segment in [-1, 1] (> 0 compartment A, < 0 B); size must equal the
  // configured segment count.
  [[nodiscard]] LinkError send_duties(std::span<const double> duty, Clock::time_point now) noexcept;
  [[nodiscard]] LinkError vent_all(Clock::time_point now) noexcept;
  [[nodiscard]] LinkError clear_fault(Clock::time_point now) noexcept;

  [[nodiscard]] LinkState state() const noexcept { return state_; }
  [[nodiscard]] const LinkTelemetry& telemetry() const noexcept { return telemetry_; }
  [[nodiscard]] const std::optional<tpu_hello>& hello() const noexcept { return hello_; }
  [[nodiscard]] const LinkStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::uint16_t last_sent_duty_seq() const noexcept { return last_duty_seq_; }
  [[nodiscard]] const PneumaticConfig& config() const noexcept { return cfg_; }
  void disconnect() noexcept;

 private:
  LinkError send(tpu_message& m, Clock::time_point now) noexcept;
  void handle(const tpu_message& m, Clock::time_point now) noexcept;
  void drop_connection() noexcept;
  void send_configure(Clock::time_point now) noexcept;

  PneumaticConfig cfg_;
  SerialPort port_;
  Deframer deframer_;
  LinkState state_{LinkState::kDisconnected};
  LinkTelemetry telemetry_{};
  std::optional<tpu_hello> hello_;
  LinkStats stats_{};
  std::uint16_t tx_seq_{0};
  std::uint16_t configure_seq_{0};
  std::uint16_t last_duty_seq_{0};
  bool asked_hello_{false};
  Clock::time_point state_since_{};
  Clock::time_point last_tx_{};
  Clock::time_point last_open_attempt_{};
  bool ever_tried_open_{false};
};

}  // namespace teleop::bridge
