#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "teleop/monitor/passivity_observer.hpp"

using namespace teleop::monitor;
using teleop::model::VecX;

namespace {
// A channel that absorbs energy at the leader port (a damper b) and delivers `gain`
// times that power at the follower port one delay T later.
struct ChannelRun {
  double dissipated = 0, min_w_uncontrolled = 0, worst_w_after = 0;
  std::uint64_t active = 0;
};

ChannelRun run_channel(double gain, bool control) {
  const double dt = 1e-3, b = 2.0;
  const int n_delay = 100;
  PassivityConfig cfg;
  cfg.control = control;
  cfg.alpha_max = 1e6;
  PassivityPort leader(cfg), follower(cfg);
  std::vector<double> e_in_leader_hist;
  VecX f(1), v(1), f_out(1);
  ChannelRun r;
  r.worst_w_after = INFINITY;
  std::vector<double> vl_hist;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt;
    // Leader port: channel acts as a damper on the leader (energy into the channel).
    v << std::sin(2.0 * t) + 0.3;
    f << -b * v(0);
    (void)leader.step(dt, f, v, 0.0, f_out);
    e_in_leader_hist.push_back(leader.e_in());
    vl_hist.push_back(v(0));
    // Follower port: delayed replica of the leader's velocity, power gain * b v^2 out.
    const int kd = k - n_delay;
    const double vf = kd >= 0 ? vl_hist[kd] : 0.0;
    const double e_in_delayed = kd >= 0 ? e_in_leader_hist[kd] : 0.0;
    v << vf;
    f << gain * b * vf;
    const PassivityResult pr = follower.step(dt, f, v, e_in_delayed, f_out);
    r.worst_w_after = std::min(r.worst_w_after, pr.w);
  }
  r.dissipated = follower.dissipated();
  r.min_w_uncontrolled = follower.min_observed();
  r.active = follower.active_steps();
  return r;
}
}  // namespace

TEST(PassivityObserver, PassiveChannelNeedsNoActiveEnergyRemoved) {
  const ChannelRun r = run_channel(0.8, true);
  EXPECT_EQ(r.active, 0u);
  EXPECT_DOUBLE_EQ(r.dissipated, 0.0);
  EXPECT_GE(r.min_w_uncontrolled, 0.0);
}

TEST(PassivityObserver, ActiveChannelIsObservedAndDampedBackToPassive) {
  const ChannelRun observed = run_channel(1.5, false);
  EXPECT_LT(observed.min_w_uncontrolled, -0.1);  // the observer sees the generated energy
  EXPECT_EQ(observed.active, 0u);                // observer only: nothing done
  const ChannelRun controlled = run_channel(1.5, true);
  EXPECT_GT(controlled.active, 100u);
  EXPECT_GT(controlled.dissipated, 0.1);
  EXPECT_GE(controlled.worst_w_after, -1e-9);  // after control the port never outputs more than came in
}

TEST(PassivityObserver, DampingBoundedByAlphaMax) {
  PassivityConfig cfg;
  cfg.alpha_max = 5.0;
  PassivityPort port(cfg);
  VecX f(1), v(1), out(1);
  f << 100.0;
  v << 1.0;
  const PassivityResult r = port.step(1e-3, f, v, 0.0, out);
  EXPECT_TRUE(r.active);
  EXPECT_DOUBLE_EQ(r.alpha, 5.0);
  EXPECT_DOUBLE_EQ(out(0), 95.0);
}
