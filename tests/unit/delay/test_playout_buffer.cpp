#include <gtest/gtest.h>

#include <cmath>

#include "teleop/delay/delay_line.hpp"
#include "teleop/delay/playout_buffer.hpp"
#include "teleop/model/types.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::delay;

namespace {
constexpr std::int64_t kMs = 1'000'000;

// Sender at 1 kHz over a jittery link into a playout buffer read by a 1 kHz receiver
// whose tick phase and clock differ from the sender's. Returns the buffer after `n` ticks.
struct Rig {
  PlayoutConfig pc;
  LinkProfile link;
  std::int64_t offset_ns = 123'456'789;  // receiver clock - sender clock
  std::int64_t phase_ns = 370'000;       // receiver ticks between sender ticks
};
}  // namespace

TEST(PlayoutBuffer, EffectiveDelayWithinOnePeriodOfTbarUnderBoundedJitter) {
  Rig rig;
  rig.link.delay_s = 0.2;
  rig.link.jitter.kind = JitterKind::kNormal;
  rig.link.jitter.sigma_s = 0.03;
  rig.link.jitter.clip_s = 0.09;  // delay never above 0.29 s
  rig.link.allow_reorder = true;
  rig.pc.delay_s = 0.3;  // Tbar above the worst delay
  DelayLine<double> line(rig.link, 1024);
  PlayoutBuffer<double> buf(rig.pc);
  buf.set_offset_ns(rig.offset_ns);
  double out = 0;
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::int64_t send = k * kMs;  // sender clock
    (void)line.push(send, std::sin(1e-3 * k));
    const std::int64_t now_sender = send + rig.phase_ns;  // same instant on the sender clock
    while (auto r = line.pop(now_sender)) (void)buf.push(r->send_ns, r->release_ns + rig.offset_ns, r->sample);
    const PlayoutOutput o = buf.output(now_sender + rig.offset_ns, out);
    if (k < 400) continue;
    ASSERT_EQ(o.status, PlayoutStatus::kFresh) << k;
    EXPECT_GE(o.effective_delay_s, 0.3 - 1e-9);
    EXPECT_LT(o.effective_delay_s, 0.3 + 1e-3);
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  EXPECT_EQ(buf.counters().late, 0u);
  EXPECT_LT(buf.excess_delay_histogram().max(), 1e-3);
}

TEST(PlayoutBuffer, LateSamplesCountedAndBridgedByHold) {
  PlayoutConfig pc;
  pc.delay_s = 0.01;
  PlayoutBuffer<double> buf(pc);
  double out = -1;
  // Samples 0..9 on time, 10..19 arrive 30 ms late, then on time again.
  for (int k = 0; k < 40; ++k) {
    const std::int64_t t = k * kMs;
    if (k < 10 || k >= 20) (void)buf.push(t, t + 2 * kMs, k);
    if (k == 35) {
      for (int j = 10; j < 20; ++j) (void)buf.push(j * kMs, t, j);  // all ten arrive now
    }
    (void)buf.output(t + 10 * kMs, out);
  }
  EXPECT_EQ(buf.counters().late, 10u);
  // The late batch is older than what was already released: discarded, not replayed.
  EXPECT_EQ(buf.counters().discarded_late, 10u);
  EXPECT_EQ(buf.counters().held, 9u);
}

TEST(PlayoutBuffer, ExtrapolationBridgesARampExactly) {
  PlayoutConfig pc;
  pc.delay_s = 0.005;
  pc.bridge = BridgeMode::kExtrapolate;
  pc.max_extrapolation_s = 0.01;
  PlayoutBuffer<double> buf(pc);
  double out = 0;
  for (int k = 0; k < 30; ++k) {
    const std::int64_t t = k * kMs;
    if (k < 10) (void)buf.push(t, t, 2.0 * k);  // ramp 2 per ms; stops after k = 9
    const PlayoutOutput o = buf.output(t, out);
    if (k >= 17 && k < 25) {  // the slot of sample k-5 >= 12 is missing
      ASSERT_EQ(o.status, PlayoutStatus::kExtrapolated);
      EXPECT_NEAR(out, 2.0 * (k - 5), 1e-9);
    }
    if (k >= 26) {
      EXPECT_EQ(o.status, PlayoutStatus::kHeld);  // gap beyond max_extrapolation
    }
  }
  EXPECT_GT(buf.counters().extrapolated, 0u);
}

TEST(PlayoutBuffer, InterpolationGivesExactlyTbar) {
  PlayoutConfig pc;
  pc.delay_s = 0.0105;  // half a period off the sample grid
  pc.interpolate = true;
  PlayoutBuffer<double> buf(pc);
  double out = 0;
  for (int k = 0; k < 50; ++k) {
    const std::int64_t t = k * kMs;
    (void)buf.push(t, t, 3.0 * k);
    const PlayoutOutput o = buf.output(t, out);
    if (k > 15) {
      EXPECT_EQ(o.status, PlayoutStatus::kFresh);
      EXPECT_NEAR(out, 3.0 * (k - 10.5), 1e-9);
      EXPECT_DOUBLE_EQ(o.effective_delay_s, 0.0105);
    }
  }
}

TEST(PlayoutBuffer, DuplicatesAndReorderedSamplesHandled) {
  PlayoutConfig pc;
  pc.delay_s = 0.01;
  PlayoutBuffer<double> buf(pc);
  EXPECT_EQ(buf.push(2 * kMs, 2 * kMs, 2.0), PlayoutPush::kAccepted);
  EXPECT_EQ(buf.push(1 * kMs, 2 * kMs, 1.0), PlayoutPush::kAccepted);  // out of order, still in time
  EXPECT_EQ(buf.push(2 * kMs, 3 * kMs, 2.0), PlayoutPush::kDuplicate);
  double out = 0;
  (void)buf.output(11 * kMs, out);
  EXPECT_EQ(out, 1.0);
  (void)buf.output(12 * kMs, out);
  EXPECT_EQ(out, 2.0);
  EXPECT_EQ(buf.counters().duplicates, 1u);
}

TEST(PlayoutBuffer, TargetDelayChangesAtTheSlewRate) {
  PlayoutConfig pc;
  pc.delay_s = 0.1;
  pc.delay_slew = 0.1;  // 0.1 s per s
  PlayoutBuffer<double> buf(pc);
  double out = 0;
  (void)buf.output(0, out);
  buf.set_target_delay_s(0.2);
  (void)buf.output(500 * kMs, out);
  EXPECT_NEAR(buf.delay_s(), 0.15, 1e-9);
  (void)buf.output(2000 * kMs, out);
  EXPECT_NEAR(buf.delay_s(), 0.2, 1e-12);
}

TEST(PlayoutBuffer, PushAndOutputAllocateNothing) {
  PlayoutConfig pc;
  pc.delay_s = 0.05;
  pc.bridge = BridgeMode::kExtrapolate;
  PlayoutBuffer<teleop::model::VecX> buf(pc);
  teleop::model::VecX x(3), out(3);
  x << 1, 2, 3;
  teleop::testing::AllocationScope scope;
  for (int k = 0; k < 2000; ++k) {
    if (k % 7 != 0) (void)buf.push(k * kMs, k * kMs, x * k);
    (void)buf.output(k * kMs, out);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(out(2), 0.0);
}

#include "teleop/delay/clock_offset.hpp"

TEST(PlayoutBuffer, WithEstimatedClockOffsetTrueDelayStaysWithinPeriodPlusUncertainty) {
  // Sender and receiver clocks differ by an unknown offset; the receiver estimates it by
  // ping-pong over an asymmetric jittery path, then plays out the state stream.
  const std::int64_t true_offset = 987'654'321;  // receiver - sender
  ClockOffsetEstimator est;
  Rng rng(11);
  for (int i = 0; i < 50; ++i) {
    const std::int64_t t1 = i * 20 * kMs;  // receiver clock
    const auto fwd = static_cast<std::int64_t>((100e-6 + 300e-6 * rng.uniform()) * 1e9);
    const auto back = static_cast<std::int64_t>((60e-6 + 100e-6 * rng.uniform()) * 1e9);
    const std::int64_t t2 = t1 - true_offset + fwd;
    const std::int64_t t3 = t2 + 10'000;
    (void)est.add(t1, t2, t3, t3 + true_offset + back);
  }
  const auto e = est.estimate(1000 * kMs);
  ASSERT_TRUE(e);
  PlayoutConfig pc;
  pc.delay_s = 0.05;
  PlayoutBuffer<double> buf(pc);
  buf.set_offset_ns(e->offset_ns);
  LinkProfile link;
  link.delay_s = 0.03;
  link.jitter.kind = JitterKind::kUniform;
  link.jitter.max_s = 0.015;
  DelayLine<double> line(link, 256);
  double out = 0;
  for (int k = 0; k < 5000; ++k) {
    const std::int64_t send = k * kMs;  // sender clock
    (void)line.push(send, 1.0 * k);
    while (auto r = line.pop(send)) (void)buf.push(r->send_ns, r->release_ns + true_offset, r->sample);
    const PlayoutOutput o = buf.output(send + true_offset, out);
    if (k < 100) continue;
    ASSERT_EQ(o.status, PlayoutStatus::kFresh);
    // True delay of the released sample, on the sender's clock.
    const double true_delay = static_cast<double>(send - o.stamp_ns) * 1e-9;
    EXPECT_GE(true_delay, 0.05 - e->uncertainty_s - 1e-9);
    EXPECT_LT(true_delay, 0.05 + 1e-3 + e->uncertainty_s);
  }
}

TEST(PlayoutBuffer, OverflowIsCountedAndNothingIsOverwritten) {
  PlayoutConfig pc;
  pc.delay_s = 1.0;
  pc.capacity = 4;
  PlayoutBuffer<double> buf(pc);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(buf.push(k * kMs, k * kMs, k), PlayoutPush::kAccepted);
  EXPECT_EQ(buf.push(4 * kMs, 4 * kMs, 4.0), PlayoutPush::kOverflow);
  EXPECT_EQ(buf.counters().overflow, 1u);
  double out = -1;
  (void)buf.output(1000 * kMs, out);
  EXPECT_EQ(out, 0.0);  // the oldest sample is still there and due first
}
