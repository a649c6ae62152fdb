// Test rig: two point masses (X = q in the plane, J = I) under the corrected RTSBT law
// with constant delays, simulated at a fine step, with the monitors fed at 1 kHz from
// both sides exactly as the nodes would (local terms + peer record one delay later).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "teleop/model/types.hpp"
#include "teleop/monitor/node_monitor.hpp"
#include "teleop/monitor/supervisor.hpp"

namespace rig {

using teleop::model::MatQ;
using teleop::model::VecQ;
using teleop::model::VecX;
namespace mon = teleop::monitor;

struct Options {
  double lambda = 1.0, k_p = 1.0, k_J = 0.5, K_s = 2.0, K_r = 2.0, B = 0.5;
  double m_s = 1.0, m_r = 0.8;
  double T_s = 0.2, T_r = 0.15;        // actual delays
  double tbar_s = 0.2, tbar_r = 0.15;  // monitor's bounds
  double K_sign = 1.0;                 // -1: destabilised (positive velocity feedback)
  double k_h = 20.0, b_h = 5.0;        // operator spring-damper toward a target
  double duration = 6.0;
  int substeps = 10;  // simulation steps per 1 ms monitor tick
  // Measurement noise on the velocities both monitors see (the law uses the truth): white,
  // E|n|^2 = qdot_noise^2, drawn at 120 Hz and held (as a motion-capture estimate);
  // report_noise: the monitors are told its sigma (the measurement allowance).
  double qdot_noise = 0.0;
  bool report_noise = true;
};

struct Result {
  mon::MonitorSummary summary;   // leader node's monitor
  double first_degraded_t = -1;  // leader supervisor left run
  mon::Cause first_cause = mon::Cause::kNone;
  double v_max = 0.0, v_end = 0.0;
  double x_err_end = 0.0;
  double first_violation_t = -1.0;
  std::vector<double> v1;
};

inline Result run(const Options& o) {
  const double h = 1e-3 / o.substeps;
  const int n_ts = static_cast<int>(std::lround(o.T_s / h));
  const int n_tr = static_cast<int>(std::lround(o.T_r / h));
  const int steps = static_cast<int>(std::lround(o.duration / h));
  std::vector<VecX> xs(steps + 1, VecX::Zero(2)), vs(steps + 1, VecX::Zero(2));
  std::vector<VecX> xr(steps + 1, VecX::Zero(2)), vr(steps + 1, VecX::Zero(2));
  xs[0] << 0.1, -0.05;
  xr[0] << -0.05, 0.1;
  mon::RtsbtParams p;
  p.lambda = o.lambda;
  p.k_p = o.k_p;
  p.k_J = o.k_J;
  p.tbar_s = o.tbar_s;
  p.tbar_r = o.tbar_r;
  p.k_s_min = o.K_s;
  p.k_r_min = o.K_r;
  mon::NodeMonitorConfig nc;
  nc.params = p;
  nc.dissipation.window_s = 0.05;
  nc.bound.transient_s = 1e9;  // bound not judged in this rig (no xi: the ball is a point)
  nc.side = mon::Side::kFollower;
  mon::NodeMonitor node_s(nc);
  nc.side = mon::Side::kLeader;
  mon::NodeMonitor node_r(nc);  // assembles V on the leader
  mon::SupervisorConfig sc;
  sc.role = mon::Role::kLeader;
  sc.sync_settle_s = 0.0;
  mon::Supervisor sup(sc);
  // Follower's monitor records wait T_s before the leader sees them.
  struct Pending {
    double t;
    VecX x;
    mon::LocalTerms terms;
  };
  std::vector<Pending> in_flight;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, o.qdot_noise / std::sqrt(2.0));  // per coordinate
  VecX n_s = VecX::Zero(2), n_r = VecX::Zero(2);
  const double sigma = o.report_noise ? o.qdot_noise : 0.0;
  std::size_t next_arrival = 0;
  Result res;
  MatQ Ms = MatQ::Identity(2, 2) * o.m_s, Mr = MatQ::Identity(2, 2) * o.m_r;
  MatQ Ds = MatQ::Identity(2, 2) * (o.K_s + o.B), Dr = MatQ::Identity(2, 2) * o.K_r;
  VecX target(2);
  target << 0.3, 0.2;
  const auto delayed = [](const std::vector<VecX>& hist, int k, int n) -> const VecX& {
    return hist[k - n >= 0 ? k - n : 0];  // at rest before t = 0
  };
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    const VecX e_s = delayed(xr, k, n_tr) - xs[k];
    const VecX e_r = delayed(xs, k, n_ts) - xr[k];
    const VecX ed_s = delayed(vr, k, n_tr) - vs[k];
    const VecX ed_r = delayed(vs, k, n_ts) - vr[k];
    const VecX s_s = vs[k] - o.lambda * e_s;
    const VecX s_r = vr[k] - o.lambda * e_r;
    const VecX tb_s = o.k_p * s_s - o.k_J * ed_s;  // (4.7) with J = I
    const VecX tb_r = o.k_p * s_r - o.k_J * ed_r;
    const VecX f_h = t < 3.0 ? VecX(o.k_h * (target - xr[k]) - o.b_h * vr[k]) : VecX(VecX::Zero(2));
    // Closed loop (4.8), exact model: M sdot = -(K (+B)) s - taubar (+ F_in)
    const VecX sd_s = (-(o.K_sign * o.K_s + o.B) * s_s - tb_s) / o.m_s;
    const VecX sd_r = (-(o.K_sign * o.K_r) * s_r - tb_r + f_h) / o.m_r;
    // qddot = sdot + lambda edot
    const VecX a_s = sd_s + o.lambda * ed_s;
    const VecX a_r = sd_r + o.lambda * ed_r;
    vs[k + 1] = vs[k] + h * a_s;
    vr[k + 1] = vr[k] + h * a_r;
    xs[k + 1] = xs[k] + h * vs[k + 1];
    xr[k + 1] = xr[k] + h * vr[k + 1];
    if (k % o.substeps != 0) continue;
    // Monitors at 1 kHz.
    if (o.qdot_noise > 0 && (k / o.substeps) % 8 == 0) {
      n_s << noise(rng), noise(rng);
      n_r << noise(rng), noise(rng);
    }
    // Measured velocity: s = qdot - lambda e. The port's r = J s stays exact: the noise's part of
    // int F^T r is not in the allowance (the rig's noisy side, the follower, measures no force).
    const VecQ ss = s_s + n_s, sr = s_r + n_r;
    const VecX vs_m = vs[k] + n_s, vr_m = vr[k] + n_r;
    const VecX zero = VecX::Zero(2);
    const mon::LocalTerms& ts = node_s.local_step(
        t, xs[k], mon::SideSignals{ss, Ms, Ds, e_s, ed_s, vs_m, s_s, zero, 0.0, nullptr, nullptr, sigma});
    (void)node_r.local_step(t, xr[k],
                            mon::SideSignals{sr, Mr, Dr, e_r, ed_r, vr_m, s_r, f_h, 0.0, nullptr, nullptr, sigma});
    in_flight.push_back(Pending{t, xs[k], ts});
    while (next_arrival < in_flight.size() && in_flight[next_arrival].t + o.T_s <= t + 1e-9) {
      const Pending& pk = in_flight[next_arrival++];
      node_r.on_peer_delay(o.T_s, 0.0, o.T_s > o.tbar_s);
      const auto a = node_r.on_peer_sample(pk.t, pk.x, pk.terms);
      if (a.status != mon::AssembleStatus::kOk) continue;
      if (node_r.last_dissipation().violated && res.first_violation_t < 0) res.first_violation_t = a.value.t;
      res.v_max = std::max(res.v_max, a.value.v1);
      res.v_end = a.value.v1;
      res.v1.push_back(a.value.v1);
    }
    const auto& so = sup.step(t, 1e-3, node_r.supervisor_inputs(true, true));
    if (so.changed && so.mode != mon::Mode::kRun && res.first_degraded_t < 0) {
      res.first_degraded_t = t;
      res.first_cause = sup.log(sup.log_size() - 1).cause;
    }
  }
  res.summary = node_r.summary();
  res.x_err_end = (xs[steps] - xr[steps]).norm();
  return res;
}

}  // namespace rig
