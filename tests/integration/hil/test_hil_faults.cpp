// The hardware path under faults (docs/faults.md, "The hardware path"): one short session per
// fault of teleop_follower --plant hardware against teleop_pneumatic_emulator --fault, driven
// by a simulated teleop_leader over Cyclone DDS, as test_hil.cpp runs the rig. Each test states
// the outcome the follower must reach (hold within a time, a fault latched and the session
// ended naming it, corrupt frames rejected and counted while tracking goes on, a version change
// re-handshaken) and the time to that safe state, measured from the instant the emulator
// injected the fault (its CLOCK_REALTIME stamp against the follower's mode changes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "hil_support.hpp"
#include "proc.hpp"
#include "teleop/testing/free_port.hpp"

namespace {

using std::chrono::seconds;
using teleop::test::load_json;
using teleop::test::Proc;
using teleop::test::slurp;

const std::string kLeader = TELEOP_LEADER_EXE;
const std::string kFollower = TELEOP_FOLLOWER_EXE;
// Faults are timed from the host's first valid frame (the follower's CONFIGURE, ~0.2 s after it
// starts); the DDS handshake and the 1.1 s pre-roll take another 2-4 s, so a fault at 5 s lands
// 1-3 s into the session, in its free phase, and 8 s of session leave room for what follows.
constexpr double kDuration = 8;

std::vector<std::string> node(const std::string& exe, int domain, const std::string& log, double duration,
                              std::vector<std::string> extra = {}) {
  return teleop::test::hil::node_args(exe, domain, log, std::to_string(duration), extra);
}

struct FaultRun {
  int follower_rc = -2;
  nlohmann::json summary;  // the follower's
  std::string follower_log, emulator_log;
  double fault_t = NAN;  // session time of the injection (follower's clock)
  std::int64_t fault_rt_ns = 0;
  double duration = kDuration;  // of the session asked for
  [[nodiscard]] const nlohmann::json& hw() const { return summary["node"]["hardware"]; }
  // Seconds from the injection to the follower's first gate hold after it (NAN: none).
  [[nodiscard]] double hold_after() const {
    for (const auto& e : summary["node"]["mode_changes"])
      if (e["to"] == "hold" && e["realtime_ns"].get<std::int64_t>() >= fault_rt_ns)
        return static_cast<double>(e["realtime_ns"].get<std::int64_t>() - fault_rt_ns) * 1e-9;
    return NAN;
  }
  // Seconds from the injection to the instant the follower named the rig's failure (NAN: none).
  [[nodiscard]] double failure_after() const {
    std::smatch m;
    static const std::regex re("rig: [^\\n]* at t=([0-9.]+) s");
    if (!std::regex_search(follower_log, m, re)) return NAN;
    return std::stod(m[1]) - fault_t;
  }
  [[nodiscard]] std::string dump() const { return follower_log + "\n--- emulator\n" + emulator_log; }
};

// One session: the emulated rig with `faults`, follower (--plant hardware) and leader together.
// `boot_ms`: the board's boot delay (start-up and after a board_reset).
FaultRun run(const std::string& name, int domain, const std::vector<std::string>& faults, int boot_ms = 200,
             double duration = kDuration) {
  FaultRun r;
  r.duration = duration;
  const std::string dir = teleop::test::fresh_dir("hil-fault-" + name);
  const std::string link = dir + "/pneumatic";
  const auto port = teleop::testing::free_udp_port();
  std::vector<std::string> emu = teleop::test::hil::emulator_args(link, port, 40, boot_ms);
  for (const auto& f : faults) emu.insert(emu.end(), {"--fault", f});
  Proc e(emu, dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  {
    Proc f(node(kFollower, domain, dir + "/f", duration,
                {"--plant", "hardware", "--serial", link, "--natnet", "127.0.0.1:" + std::to_string(port)}),
           dir + "/f.log");
    Proc l(node(kLeader, domain, dir + "/l", duration), dir + "/l.log");
    r.follower_rc = f.wait_for(seconds(40));
    l.signal(SIGTERM);
    (void)l.wait_for(seconds(10));
  }
  e.signal(SIGTERM);
  (void)e.wait_for(seconds(5));
  r.follower_log = slurp(dir + "/f.log");
  r.emulator_log = slurp(dir + "/emu.log");
  if (std::filesystem::exists(dir + "/f/summary.json")) r.summary = load_json(dir + "/f/summary.json");
  std::smatch m;
  static const std::regex fired("fault [a-z_]+ fired at [^\\n]*realtime_ns ([0-9]+)");
  if (std::regex_search(r.emulator_log, m, fired)) r.fault_rt_ns = std::stoll(m[1]);
  if (r.fault_rt_ns != 0 && !r.summary.is_null())
    r.fault_t =
        static_cast<double>(r.fault_rt_ns - r.summary["node"]["session"]["epoch_realtime_ns"].get<std::int64_t>()) *
        1e-9;
  std::printf("[%s] follower exit %d, fault at session t=%.3f s, first hold after %.3f s, failure after %.3f s\n",
              name.c_str(), r.follower_rc, r.fault_t, r.summary.is_null() ? NAN : r.hold_after(), r.failure_after());
  return r;
}

// The injection happened inside the session (not before it started, not after it ended).
void expect_in_session(const FaultRun& r) {
  ASSERT_NE(r.fault_rt_ns, 0) << "the emulator never fired the fault\n" << r.dump();
  ASSERT_FALSE(r.summary.is_null()) << r.dump();
  EXPECT_GT(r.fault_t, 0.0) << "fault before the session started\n" << r.dump();
  EXPECT_LT(r.fault_t, r.duration - 2.0) << "fault too late to see the outcome\n" << r.dump();
}

// A watchdog reset (the firmware hung): the rebooted board says HELLO with the cause, which the
// firmware latches as a fault; the follower holds while the board is silent, then ends the
// session naming the fault. The board is vented from the reset on (pins in reset are inputs).
TEST(HardwareInTheLoopFaults, BoardResetByWatchdogHoldsWhileSilentThenEndsWithExit7NamingTheFault) {
  const FaultRun r = run("board-reset", 170, {"board_reset@5"}, 500);
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 7) << r.dump();
  EXPECT_NE(r.follower_log.find("rig: pneumatic board latched a fault"), std::string::npos) << r.dump();
  EXPECT_NE(r.follower_log.find("fault bits 0x"), std::string::npos) << r.dump();
  EXPECT_EQ(r.hw()["serial"]["unexpected_resets"].get<int>(), 1);
  EXPECT_EQ(r.hw()["serial"]["board_reset_cause"].get<int>(), 8);  // TPU_RESET_WATCHDOG
  // Silent from the reset: held after board_silent_s (0.2 s) + a tick, failed once HELLO came
  // (boot delay 0.5 s) and the first TELEMETRY showed the latched bit.
  EXPECT_LT(r.hold_after(), 0.25) << r.dump();
  EXPECT_LT(r.failure_after(), 0.5 + 0.15) << r.dump();
}

// A reset that latches nothing (reset button, power glitch without brown-out): the follower
// holds while the board is silent, the link configures the rebooted board again, and the
// session resyncs and runs to its end.
TEST(HardwareInTheLoopFaults, BoardResetExternalHoldsWhileSilentThenResyncsAndTheSessionEnds0) {
  const FaultRun r = run("board-reset-ext", 171, {"board_reset@5:external"}, 500);
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 0) << r.dump();
  EXPECT_EQ(r.hw()["serial"]["unexpected_resets"].get<int>(), 1);
  EXPECT_EQ(r.hw()["failure"].get<std::string>(), "none");
  EXPECT_LT(r.hold_after(), 0.25) << r.dump();
  EXPECT_GE(r.summary["node"]["resyncs"].get<int>(), 1) << r.dump();
  EXPECT_TRUE(r.hw()["link_ready"].get<bool>());
}

// Segment 0's B valve (the one the posture q_rest = -0.3 drives, at ~5 % duty) sticks where it is.
// Before the fix nothing noticed: the session ended 0 with 41 mm rms sync error (7.7 mm without
// the fault). Once the law asks for more of that compartment (the operator pulls from session
// t = 5 s) its pressure stays put while its duty moves: the follower names the valve and ends.
TEST(HardwareInTheLoopFaults, ValveStuckIsSeenInTheBoardsPressuresAndEndsTheSessionWithExit7) {
  const FaultRun r = run("valve-stuck", 172, {"valve_stuck@5:0:b"}, 200, 10);
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 7) << r.dump();
  EXPECT_NE(r.follower_log.find("rig: pneumatic valve stuck"), std::string::npos) << r.dump();
  EXPECT_NE(r.follower_log.find("segment 0 compartment B stuck"), std::string::npos) << r.dump();
  // Not before the valve stuck, and within the check's 2 s of windows after the law's demand has
  // grown by 0.01 duty: 1.5-3 s into the pull at 5 s in 12 of 13 runs (docs/faults.md); in one the
  // law's own drift before the pull moved it that far, and the stuck valve was named at +0.58 s.
  EXPECT_GT(r.failure_after(), 0.0) << r.dump();
  EXPECT_LT(r.fault_t + r.failure_after(), 9.5) << r.dump();
}

// One bit in a thousand bytes flipped both ways: every corrupt frame fails its CRC on either end
// and is counted; the session keeps tracking (no hold, no fault) and ends normally.
TEST(HardwareInTheLoopFaults, SerialCorruptionIsRejectedAndCountedWhileTheSessionTracks) {
  const FaultRun r = run("serial-corrupt", 173, {"serial_corrupt@3:1e-3"});
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 0) << r.dump();
  const auto& s = r.hw()["serial"];
  // Every flipped byte costs the frame it is in, on the end that receives it: the two ends'
  // rejects add up to the flips (a flip that makes or breaks a 0x00 delimiter costs two frames,
  // two flips in one frame one; 27 flips gave 27-29 rejects in the runs of docs/faults.md).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.emulator_log, m, std::regex("serial_corrupt flipped ([0-9]+) of ([0-9]+) bytes")))
      << r.emulator_log;
  const int flipped = std::stoi(m[1]);
  const int host = s["crc_errors"].get<int>() + s["framing_errors"].get<int>() + s["parse_errors"].get<int>();
  const int board = s["board_crc_errors"].get<int>() + s["board_frame_errors"].get<int>();
  EXPECT_GT(flipped, 10) << "p = 1e-3 over ~35,000 bytes";
  EXPECT_GE(host, 1) << s.dump();
  EXPECT_GE(board, 1) << s.dump();
  EXPECT_GE(host + board, flipped * 8 / 10) << s.dump();
  EXPECT_LE(host + board, 2 * flipped) << s.dump();
  EXPECT_EQ(r.hw()["failure"].get<std::string>(), "none");
  EXPECT_EQ(r.hw()["fault_bits"].get<int>(), 0);
  EXPECT_EQ(r.summary["node"]["holds"].get<int>(), 0) << r.dump();
  EXPECT_LT(r.summary["sync_error_m"]["rms"].get<double>(), 0.02)
      << "tracking as without the fault (7.7 mm; 7.1-7.6 mm measured with it)";
}

// 0.3 s without motion capture: the estimate is held for hold_s (0.2 s), then stale; the follower
// holds (valves vented) until frames return, resyncs, and the session ends normally.
TEST(HardwareInTheLoopFaults, MocapDropHoldsAfterHoldSThenResyncsAndTheSessionEnds0) {
  const FaultRun r = run("mocap-drop", 174, {"mocap_drop@5:0.3"});
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 0) << r.dump();
  EXPECT_EQ(r.hw()["failure"].get<std::string>(), "none");
  EXPECT_GE(r.hw()["mocap"]["frame_gaps"].get<int>(), 1);
  EXPECT_GT(r.hold_after(), 0.15) << r.dump();  // not before the estimator's hold_s ran out
  EXPECT_LT(r.hold_after(), 0.25) << r.dump();
  EXPECT_GE(r.summary["node"]["resyncs"].get<int>(), 1) << r.dump();
}

// The tip cluster's two markers exchange labels: the estimate of q[2] would jump ~0.47 rad.
// The plausibility gate rejects every swapped frame, and after hold_s of them the follower ends
// the session naming the motion capture implausible.
TEST(HardwareInTheLoopFaults, MarkerSwapIsRejectedNeverTrackedAndEndsTheSessionWithExit7) {
  const FaultRun r = run("marker-swap", 175, {"marker_swap@5"});
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 7) << r.dump();
  EXPECT_NE(r.follower_log.find("rig: motion capture implausible"), std::string::npos) << r.dump();
  EXPECT_GE(r.hw()["estimate_jump_frames"].get<int>(), 20);
  EXPECT_TRUE(r.hw()["estimate_implausible"].get<bool>());
  EXPECT_LT(r.hold_after(), 0.3) << r.dump();
  EXPECT_LT(r.failure_after(), 0.3) << r.dump();
}

// Motive's streaming version changed from 4.1 to 3.1 mid-session, no client told: the follower's
// client sees frames that do not parse, asks for SERVERINFO again and reads 3.1 from there;
// motion capture stays fresh enough that the session neither holds nor fails.
TEST(HardwareInTheLoopFaults, NatNetVersionChangedByTheServerIsReHandshakenWithoutAHold) {
  const FaultRun r = run("natnet-version", 176, {"natnet_version@5:3.1"});
  expect_in_session(r);
  EXPECT_EQ(r.follower_rc, 0) << r.dump();
  EXPECT_EQ(r.hw()["mocap"]["rehandshakes"].get<int>(), 1);
  EXPECT_EQ(r.hw()["mocap"]["version_changes"].get<int>(), 1);
  EXPECT_EQ(r.hw()["mocap"]["stream_version"].get<std::string>(), "3.1");
  EXPECT_LE(r.hw()["mocap"]["parse_errors"].get<int>(), 10);
  EXPECT_EQ(r.summary["node"]["holds"].get<int>(), 0) << r.dump();
}

}  // namespace
