// The host's defences against the rig faults of docs/faults.md ("The hardware path"): a stuck
// valve seen in the board's pressures (ValveCheck), swapped motion-capture markers caught by the
// estimator's plausibility gate, and a NatNet version changed by the server under a running
// client (re-handshake). Each against the emulators' own models and bytes.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <thread>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/bridge/valve_check.hpp"
#include "teleop/emulators/natnet_server.hpp"
#include "teleop/emulators/pneumatic_valves.hpp"
#include "teleop/emulators/rig_geometry.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
namespace bn = teleop::bridge::natnet;
using namespace std::chrono_literals;

namespace {

// Runs the emulated valves 1 kHz for `seconds` under a signed duty per segment (what the board
// applies), with channel `stuck` (-1: none) held at `stuck_duty`, and feeds the check a
// TELEMETRY every 10 ms as the board sends it. Returns the time of the first fault (-1: none).
double run_valves(tb::ValveCheck& check, em::PneumaticValves& v, double (*duty_at)(double), int stuck,
                  std::uint16_t stuck_duty, double seconds) {
  tb::LinkTelemetry t;
  t.valid = true;
  t.segments = 1;
  std::array<std::uint16_t, 2> ch{};
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    const double s = k * 1e-3;
    const double d = duty_at(s);
    ch[0] = d > 0 ? static_cast<std::uint16_t>(d * 10000) : 0;
    ch[1] = d < 0 ? static_cast<std::uint16_t>(-d * 10000) : 0;
    if (stuck >= 0) ch[static_cast<std::size_t>(stuck)] = stuck_duty;
    v.substep(1e-3, ch);
    if (k % 10 == 0) {
      t.duty[0] = d;
      t.pressure_kpa[0] = v.pressure_kpa()[0];
      t.pressure_kpa[1] = v.pressure_kpa()[1];
      check.update(t, s);
      if (check.fault() != tb::ValveFault::kNone) return s;
    }
  }
  return -1;
}

em::PneumaticValves one_segment() {
  em::PneumaticValvesConfig c;
  c.segments = 1;
  em::PneumaticValves v(c);
  v.reset(1e-3);
  return v;
}

TEST(RigFaultValveCheck, HonestValvesUnderAFastSignChangingCommandNeverTrip) {
  tb::ValveCheck check;
  auto v = one_segment();
  // 2 Hz full-swing square wave, then a slow sine: each compartment fills and exhausts as told.
  auto duty = [](double s) { return s < 5 ? (std::fmod(s, 0.5) < 0.25 ? 0.8 : -0.8) : 0.9 * std::sin(3.0 * s); };
  EXPECT_EQ(run_valves(check, v, duty, -1, 0, 10.0), -1.0) << tb::to_string(check.fault());
}

TEST(RigFaultValveCheck, AValveStuckOpenIsFoundWhenTheCommandLeavesIt) {
  tb::ValveCheck check;
  auto v = one_segment();
  // A at 0.6 until 1 s (stuck there from 0.5 s), then the host drives B: A stays pressurised.
  auto duty = [](double s) { return s < 1.0 ? 0.6 : -0.4; };
  const double at = run_valves(check, v, duty, 0, 6000, 3.0);
  ASSERT_GT(at, 0) << "not detected";
  EXPECT_EQ(check.fault(), tb::ValveFault::kStuckOpen);
  EXPECT_EQ(check.segment(), 0);
  EXPECT_EQ(check.compartment(), 0);
  EXPECT_GT(check.pressure_kpa(), 20.0);
  EXPECT_NEAR(at, 1.0 + 0.5, 0.03);  // the 0.5 s window from the moment A was no longer driven
}

TEST(RigFaultValveCheck, AValveStuckClosedIsFoundWhenDrivenHard) {
  tb::ValveCheck check;
  auto v = one_segment();
  auto duty = [](double s) { return s < 1.0 ? 0.0 : -0.5; };  // B driven from 1 s, its valve never opens
  const double at = run_valves(check, v, duty, 1, 0, 3.0);
  ASSERT_GT(at, 0);
  EXPECT_EQ(check.fault(), tb::ValveFault::kStuckClosed);
  EXPECT_EQ(check.compartment(), 1);
  EXPECT_NEAR(at, 1.5, 0.03);
}

TEST(RigFaultValveCheck, AValveStuckAtALowDutyIsFoundWhenItsPressureDoesNotFollowTheCommand) {
  // What the HIL session shows: segment 0's B valve sticks at 0.05 while the law slowly asks for
  // more (0.05 -> 0.12 over 4 s); the compartment stays at ~18 kPa, below the stuck-open bar.
  tb::ValveCheck check;
  auto v = one_segment();
  auto duty = [](double s) { return s < 2.0 ? -0.05 : -(0.05 + 0.0175 * (s - 2.0)); };
  const double at = run_valves(check, v, duty, 1, 500, 8.0);
  ASSERT_GT(at, 0) << "not detected";
  EXPECT_EQ(check.fault(), tb::ValveFault::kStuckFrozen);
  EXPECT_EQ(check.compartment(), 1);
  EXPECT_NEAR(check.pressure_kpa(), 18.0, 2.0);
  EXPECT_GT(at, 2.5);  // not before the command moved
  EXPECT_LT(at, 3.6);  // 0.0175 per s: windows 1.5 s apart differ by 0.01 from ~3 s on
}

TEST(RigFaultValveCheck, HonestValvesOnSlowRampsAndNoisyLowDutiesNeverTrip) {
  tb::ValveCheck check;
  auto v = one_segment();
  // Slow ramps up and down inside (0, 0.5] on A, then B, with +-0.02 of 50 Hz torque noise.
  auto duty = [](double s) {
    const double noise = 0.02 * std::sin(2 * M_PI * 50 * s);
    if (s < 6) return 0.05 + 0.07 * s + noise;         // 0.05 -> 0.47
    if (s < 12) return 0.47 - 0.07 * (s - 6) + noise;  // and back
    return -(0.05 + 0.02 * (s - 12)) + noise;          // B, 0.02 per s
  };
  EXPECT_EQ(run_valves(check, v, duty, -1, 0, 20.0), -1.0) << tb::to_string(check.fault());
}

TEST(RigFaultValveCheck, AValveInItsDeadZonePassingNoAirIsNotCalledStuck) {
  // A real solenoid below its minimum pulse width does not open: duty moves, pressure stays ~0.
  // That is the calibration's business (its duty_min), not a stuck valve.
  tb::ValveCheck check;
  auto v = one_segment();
  auto duty = [](double s) { return 0.01 + 0.01 * s; };  // 0.01 -> 0.05 over 4 s
  EXPECT_EQ(run_valves(check, v, duty, 0, 0, 4.0), -1.0) << tb::to_string(check.fault());
}

tb::PlanarEstimatorConfig planar_config(const em::RigGeometry& g, int segments) {
  tb::PlanarEstimatorConfig c;
  for (int k = 0; k <= segments; ++k) c.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
  return c;
}

// 120 Hz frames of a 3-segment rig bending at `rate` rad/s; markers a and b swap ids from
// `swap_from` (seconds) to `swap_to`. Returns the estimator after `seconds`.
struct SwapRun {
  double worst_error = 0;  // |estimate - truth| over the run, frames before the swap
  double worst_error_after = 0;
};
SwapRun feed(tb::ConfigurationEstimator& est, double rate, double swap_from, double swap_to, double seconds) {
  em::RigGeometry g;
  SwapRun r;
  const double dt = 1.0 / 120.0;
  for (int k = 0; k * dt < seconds; ++k) {
    const double t = k * dt;
    const double q[3] = {-0.3 + 0.5 * std::sin(rate * t), 0.3, 0.3 + 0.2 * std::sin(rate * t)};
    bn::FrameOfData f;
    em::planar_frame(g, q, f);
    if (t >= swap_from && t < swap_to) std::swap(f.labeled_markers[6].id, f.labeled_markers[7].id);
    est.update(f, t);
    const auto& e = est.estimate(t);
    if (e.status == tb::EstimateStatus::kNone) continue;
    double err = 0;
    for (int i = 0; i < 3; ++i) err = std::max(err, std::abs(e.q[i] - q[i]));
    // Held and stale estimates are the last accepted measurement (the node holds on stale ones):
    // what matters is whether a swapped frame ever became the estimate.
    if (e.status != tb::EstimateStatus::kFresh) continue;
    double& worst = t < swap_from ? r.worst_error : r.worst_error_after;
    worst = std::max(worst, err);
  }
  return r;
}

TEST(RigFaultMarkerSwap, WithoutTheGateASwappedTipClusterMovesTheEstimateSilently) {
  tb::ConfigurationEstimator est(planar_config(em::RigGeometry{}, 3));  // EstimatorTiming default: gate off
  const SwapRun r = feed(est, 2.0, 1.0, 10.0, 2.0);
  EXPECT_LT(r.worst_error, 0.02);
  EXPECT_GT(r.worst_error_after, 0.3) << "the swap passes the cross-product check and bends q[2]";
  EXPECT_EQ(est.estimate(2.0).status, tb::EstimateStatus::kFresh);
  EXPECT_EQ(est.estimate(2.0).jumps, 0u);
}

TEST(RigFaultMarkerSwap, TheGateRejectsTheSwapAndLatchesItImplausibleAfterHoldS) {
  tb::EstimatorTiming timing;
  timing.hold_s = 0.2;
  timing.max_jump_rad = 0.3;
  tb::ConfigurationEstimator est(planar_config(em::RigGeometry{}, 3), timing);
  const SwapRun r = feed(est, 2.0, 1.0, 10.0, 2.0);
  const auto& e = est.estimate(2.0);
  EXPECT_LT(r.worst_error, 0.02);
  EXPECT_LT(r.worst_error_after, 0.05) << "no swapped frame reached the estimate";
  EXPECT_TRUE(e.implausible);
  EXPECT_EQ(e.status, tb::EstimateStatus::kStale);
  EXPECT_EQ(e.jump_index, 2);
  EXPECT_GT(e.jump_rad, 0.3);
  EXPECT_GE(e.jumps, 24u);  // 0.2 s of 120 Hz frames before the latch
}

TEST(RigFaultMarkerSwap, AOneFrameMislabelIsRejectedAndForgottenNotLatched) {
  tb::EstimatorTiming timing;
  timing.hold_s = 0.2;
  timing.max_jump_rad = 0.3;
  tb::ConfigurationEstimator est(planar_config(em::RigGeometry{}, 3), timing);
  const SwapRun r = feed(est, 2.0, 1.0 - 0.5 / 120.0, 1.0 + 1.5 / 120.0, 3.0);  // frames 120 and 121 swapped
  const auto& e = est.estimate(3.0);
  EXPECT_FALSE(e.implausible);
  EXPECT_EQ(e.status, tb::EstimateStatus::kFresh);
  EXPECT_EQ(e.jumps, 2u);
  EXPECT_LT(r.worst_error_after, 0.05);
}

TEST(RigFaultMarkerSwap, TheGatePassesFastHonestMotionAndGapsAfterDroppedFrames) {
  tb::EstimatorTiming timing;
  timing.hold_s = 0.2;
  timing.max_jump_rad = 0.3;
  tb::ConfigurationEstimator est(planar_config(em::RigGeometry{}, 3), timing);
  (void)feed(est, 10.0, 100.0, 100.0, 3.0);  // 5 rad/s peak on q[0]: faster than the rig moves
  EXPECT_EQ(est.estimate(3.0).jumps, 0u);
  // 0.3 s without frames, then the arm elsewhere (it relaxed meanwhile): a restart, not a jump.
  em::RigGeometry g;
  bn::FrameOfData f;
  const double q[3] = {0.5, -0.4, 0.6};
  em::planar_frame(g, q, f);
  est.update(f, 3.3);
  EXPECT_EQ(est.estimate(3.3).status, tb::EstimateStatus::kFresh);
  EXPECT_NEAR(est.estimate(3.3).q[0], 0.5, 1e-4);
  EXPECT_EQ(est.estimate(3.3).jumps, 0u);
}

TEST(RigFaultNatNetVersion, AClientReHandshakesWhenTheServerChangesItsVersionUnannounced) {
  em::NatNetServerConfig sc;
  sc.command_port = 0;
  sc.version = {4, 1, 0, 0};
  sc.noise_m = 0;
  sc.latency_s = 0.001;
  em::NatNetServer server(sc);
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  tb::NatNetClient client(cc);
  client.open();
  em::RigGeometry g;
  const double q[3] = {0.2, -0.1, 0.3};
  bn::FrameOfData truth;
  em::planar_frame(g, q, truth);
  std::uint32_t before = 0, after = 0;
  tb::StampedFrame out;
  const auto start = std::chrono::steady_clock::now();
  for (auto now = start; now - start < 1500ms; now = std::chrono::steady_clock::now()) {
    if (now - start >= 600ms && server.stream_version().major == 4) server.set_stream_version({3, 1, 0, 0});
    server.publish(truth, now);
    server.service(now);
    if (client.poll(out, 0ms)) (now - start < 600ms ? before : after) += 1;
    std::this_thread::sleep_for(8ms);
  }
  EXPECT_GT(before, 30u);
  EXPECT_GT(after, 60u) << "frames resume in the new layout";
  EXPECT_EQ(client.stream_version().major, 3);
  EXPECT_EQ(client.stream_version().minor, 1);
  EXPECT_EQ(client.stats().rehandshakes, 1u);
  EXPECT_EQ(client.stats().version_changes, 1u);
  EXPECT_GE(client.stats().parse_errors, tb::NatNetClient::kRehandshakeAfter);
  EXPECT_LE(client.stats().parse_errors, 10u) << "a few frames lost, not the stream";
  EXPECT_EQ(out.frame.labeled_marker_count, 8);
}

}  // namespace
