// PneumaticLink against the firmware logic on a pty (openpty): hello after the open-induced
// reset, configuration, duties reaching the board, watchdog venting on host silence, and
// unplug/replug through closing and recreating the pty.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "teleop/bridge/pneumatic_link.hpp"
#include "teleop/emulators/pty_board.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
using namespace std::chrono_literals;

namespace {

std::string temp_link(const char* tag) {
  return (std::filesystem::temp_directory_path() /
          (std::string("teleop_pty_") + tag + "_" + std::to_string(::getpid())))
      .string();
}

// Runs host and board on one thread, in 1 ms steps of wall time.
struct Rig {
  em::PtyBoard board;
  tb::PneumaticLink link;
  tb::Clock::time_point t0 = tb::Clock::now();

  Rig(const char* tag, tb::PneumaticConfig cfg)
      : board(em::PtyBoardConfig{temp_link(tag), 100}), link([&] {
          cfg.device = temp_link(tag);
          return cfg;
        }()) {}

  std::uint32_t board_ms() const {
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(tb::Clock::now() - t0).count());
  }
  template <class Pred>
  bool run_until(Pred done, std::chrono::milliseconds limit, bool host_active = true) {
    const auto end = tb::Clock::now() + limit;
    while (tb::Clock::now() < end) {
      if (host_active) link.service(tb::Clock::now());
      board.step(board_ms());
      if (done()) return true;
      std::this_thread::sleep_for(1ms);
    }
    return false;
  }
};

tb::PneumaticConfig fast_config() {
  tb::PneumaticConfig c;
  c.get_hello_after = 1000ms;
  c.hello_timeout = 2000ms;
  c.reopen_interval = 50ms;
  c.board = {100, 200, 1450, TPU_DUTY_FULL, 2000, 2};
  return c;
}

}  // namespace

TEST(PneumaticLink, WaitsForHelloThenConfiguresBoard) {
  Rig rig("hello", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  ASSERT_TRUE(rig.link.hello().has_value());
  EXPECT_EQ(rig.link.hello()->reset_cause, TPU_RESET_EXTERNAL);  // the open "reset" it
  EXPECT_EQ(rig.board.board().cfg.segments, 2);
  EXPECT_EQ(rig.board.board().cfg.duty_slew, 2000);
}

TEST(PneumaticLink, DutiesReachTheBoardAndComeBackInTelemetry) {
  Rig rig("duties", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  const double duty[2] = {0.4, -0.3};
  ASSERT_EQ(rig.link.send_duties(duty, tb::Clock::now()), tb::LinkError::kOk);
  const std::uint16_t seq = rig.link.last_sent_duty_seq();
  ASSERT_TRUE(rig.run_until(
      [&] {
        const auto& t = rig.link.telemetry();
        return t.valid && t.last_applied_seq == seq && t.duty[0] > 0.399 && t.duty[1] < -0.299;
      },
      1000ms));
  EXPECT_EQ(rig.board.board().channel_duty[0], 4000);
  EXPECT_EQ(rig.board.board().channel_duty[1], 0);
  EXPECT_EQ(rig.board.board().channel_duty[3], 3000);
}

TEST(PneumaticLink, HeartbeatsKeepTheBoardWatchdogQuiet) {
  Rig rig("heartbeat", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  rig.run_until([] { return false; }, 600ms);  // no duties sent, only heartbeats
  EXPECT_EQ(rig.board.board().fault_bits, 0);
}

TEST(PneumaticLink, BoardVentsWhenHostFallsSilent) {
  Rig rig("silent", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  const double duty[2] = {0.5, 0.5};
  ASSERT_EQ(rig.link.send_duties(duty, tb::Clock::now()), tb::LinkError::kOk);
  rig.run_until([&] { return rig.board.board().channel_duty[0] > 0; }, 500ms);
  ASSERT_TRUE(rig.run_until([&] { return rig.board.board().fault_bits != 0; }, 1000ms, false));
  EXPECT_EQ(rig.board.board().fault_bits, TPU_FAULT_HOST_SILENT);
  EXPECT_EQ(rig.board.board().channel_duty[0], 0);
  // The host sees the latched fault and its duties refused until it clears it.
  ASSERT_TRUE(rig.run_until([&] { return rig.link.telemetry().fault_bits == TPU_FAULT_HOST_SILENT; }, 500ms));
  ASSERT_EQ(rig.link.clear_fault(tb::Clock::now()), tb::LinkError::kOk);
  ASSERT_TRUE(rig.run_until([&] { return rig.link.telemetry().fault_bits == 0; }, 500ms));
}

TEST(PneumaticLink, DetectsUnplugAndReconnectsAfterReplug) {
  Rig rig("replug", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  rig.board.unplug();
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kDisconnected; }, 500ms));
  EXPECT_EQ(rig.link.stats().unplugs, 1u);
  const double duty[2] = {0.1, 0.1};
  EXPECT_EQ(rig.link.send_duties(duty, tb::Clock::now()), tb::LinkError::kNotReady);
  rig.board.replug();
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  EXPECT_EQ(rig.link.stats().opens, 2u);
  EXPECT_EQ(rig.board.resets(), 2u);
  EXPECT_EQ(rig.link.send_duties(duty, tb::Clock::now()), tb::LinkError::kOk);
}

TEST(PneumaticLink, LineNoiseIsCountedAndDoesNotBreakTheLink) {
  Rig rig("noise", fast_config());
  ASSERT_TRUE(rig.run_until([&] { return rig.link.state() == tb::LinkState::kReady; }, 3000ms));
  const std::uint8_t noise[] = {0x12, 0x34, 0x00, 0x05, 0x99, 0x98, 0x97, 0x96, 0x00};
  rig.board.inject_to_host(noise);
  const auto before = rig.link.stats().frames_rx;
  ASSERT_TRUE(rig.run_until([&] { return rig.link.stats().frames_rx > before + 5; }, 1000ms));
  EXPECT_GE(rig.link.stats().crc_errors + rig.link.stats().framing_errors, 1u);
  EXPECT_EQ(rig.link.state(), tb::LinkState::kReady);
}

TEST(SerialPort, OpenFailsWithErrnoForMissingDevice) {
  tb::SerialPort p;
  EXPECT_EQ(p.open("/nonexistent/tty", 115200), tb::IoStatus::kError);
  EXPECT_NE(p.last_errno(), 0);
  EXPECT_EQ(p.open("/dev/null", 123), tb::IoStatus::kError);  // unsupported baud
}

TEST(SerialPort, ReadTimesOutAtTheDeadline) {
  em::PtyBoard board(em::PtyBoardConfig{});
  tb::SerialPort p;
  ASSERT_EQ(p.open(board.slave_path(), 115200), tb::IoStatus::kOk);
  std::uint8_t buf[8];
  const auto r = p.read_some(buf, tb::Clock::now() + 20ms);
  EXPECT_EQ(r.status, tb::IoStatus::kTimeout);
  EXPECT_EQ(r.bytes, 0u);
}
