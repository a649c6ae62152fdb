// Dissipation check of Theorem 4.1 in integral form over sliding windows:
//   V(t) - V(t - W) <= int_{t-W}^t ( -z^T Q z + xi ) dsigma + tol(t, W).
// Fed with V_2 (4.17) it holds with any external forces (their power terms cancel
// exactly); with V_1 only without forces. The tolerance covers what sampling adds
// (derivation in docs/monitor.md):
//   quad: trapezoid error of the right-hand side, estimated per step as h |Delta^2 g| / 12
//         (g = -z^T Q z + xi, Delta^2 its second difference);
//   interp: error of V at each window end from interpolating local records to the peer's
//         stamp, |Delta^2 V| / 8 per end;
//   unmodelled: int of the power the controllers report as outside the proof's closed loop
//         (zero-order hold of the torque, torque limits; see storage_terms.hpp);
//   abs_tol + rel_tol max|V| for rounding and the O(h^2) error of V's own window integrals;
//   inertia: when the storage's 1/2 s^T M s uses a model's M^0 instead of the plant's M, its
//         error is at most rho 1/2 s^T M^0 s at each window end (rho: the relative inertia
//         uncertainty, see allowance() below), passed per sample as `allowance`.
// Fixed-capacity ring of cumulative sums: O(1) amortised per sample, no allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace teleop::monitor {

struct DissipationConfig {
  double window_s = 0.05;   // W
  double period_s = 1e-3;   // nominal sample spacing (sizes the ring)
  double max_gap_s = 0.01;  // a larger gap between samples restarts the history
  double abs_tol = 1e-6;    // J
  double rel_tol = 1e-6;
};

struct DissipationResult {
  bool checked = false;  // a full window was available
  bool violated = false;
  double dv = 0.0;         // V(t) - V(t - W)
  double allowed = 0.0;    // right-hand side incl. tolerance
  double tolerance = 0.0;  // the tolerance part of allowed
  [[nodiscard]] double excess() const noexcept { return dv - allowed; }
};

struct DissipationCounters {
  std::uint64_t samples = 0, windows = 0, violations = 0, events = 0, restarts = 0;
  // Samples that checked no window, by reason (samples = windows + the four below):
  std::uint64_t invalid = 0;        // the caller said the theorem does not cover it (lambda moving, uncoupled)
  std::uint64_t non_finite = 0;     // V or the right-hand side not finite
  std::uint64_t gap = 0;            // the first sample after a gap or a time step backwards (history restarts)
  std::uint64_t warming_up = 0;     // history shorter than one window since the last restart
  std::uint64_t short_history = 0;  // ring full before covering W: samples come faster than 2x period_s
  double worst_excess = -INFINITY;  // max of dv - allowed over checked windows
  double worst_ratio = -INFINITY;   // max of (dv - int rhs) / tolerance (> 1: violation)
  // Tightness where the right-hand side is well above the tolerance: max of
  // (dv - int rhs) / |int rhs|; near 0 the inequality is nearly an equality there.
  double worst_relative = -INFINITY;
};

class DissipationCheck {
 public:
  explicit DissipationCheck(const DissipationConfig& cfg)
      : cfg_(cfg), ring_(2 * static_cast<std::size_t>(std::ceil(cfg.window_s / cfg.period_s)) + 16) {}

  // One assembled sample. valid = false (lambda changing, not in run mode, ...) restarts.
  DissipationResult push(double t, double v, double zqz, double xi, double unmodelled = 0.0, bool valid = true,
                         double allowance = 0.0) noexcept {
    DissipationResult r;
    ++c_.samples;
    const double g = -zqz + xi;
    const bool finite = std::isfinite(v) && std::isfinite(g);
    const bool gap = size_ > 0 && (t - back().t > cfg_.max_gap_s || t <= back().t);
    if (!valid || !finite || gap) {
      if (size_ > 0) ++c_.restarts;
      size_ = head_ = 0;
      prev_violated_ = false;
      if (!valid) {
        ++c_.invalid;
        return r;
      }
      if (!finite) {
        ++c_.non_finite;
        return r;
      }
    }
    bool counted = false;  // a gap sample starts the new history: counted as gap, not warming up
    if (gap) {
      ++c_.gap;
      counted = true;
    }
    Entry e;
    e.t = t;
    e.v = v;
    e.g = g;
    e.unmodelled = unmodelled;
    e.allowance = allowance;
    if (size_ > 0) {
      const Entry& p = back();
      const double h = t - p.t;
      e.cum_g = p.cum_g + 0.5 * h * (g + p.g);
      e.cum_unmodelled = p.cum_unmodelled + 0.5 * h * (unmodelled + p.unmodelled);
      e.cum_quad = p.cum_quad;
      if (size_ > 1) {
        const Entry& pp = at(size_ - 2);
        e.cum_quad += h * std::abs(g - 2.0 * p.g + pp.g) / 12.0;
        e.d2v = std::abs(v - 2.0 * p.v + pp.v);
      }
    }
    if (size_ == ring_.size()) {
      head_ = (head_ + 1) % ring_.size();
      --size_;
    }
    ring_[(head_ + size_) % ring_.size()] = e;
    ++size_;
    // Keep exactly one entry at or before t - W.
    const double start = t - cfg_.window_s;
    while (size_ >= 2 && at(1).t <= start) {
      head_ = (head_ + 1) % ring_.size();
      --size_;
    }
    if (size_ < 2 || at(0).t > start + 1e-12) {
      if (size_ == ring_.size()) ++c_.short_history;
      if (!counted) ++c_.warming_up;
      return r;
    }
    const Entry& j = at(0);
    const Entry& k = back();
    r.checked = true;
    r.dv = k.v - j.v;
    const double rhs = k.cum_g - j.cum_g;
    r.tolerance = (k.cum_quad - j.cum_quad) + (k.cum_unmodelled - j.cum_unmodelled) + (k.d2v + j.d2v) / 8.0 +
                  cfg_.abs_tol + cfg_.rel_tol * std::max(std::abs(k.v), std::abs(j.v)) + k.allowance + j.allowance;
    r.allowed = rhs + r.tolerance;
    r.violated = r.dv > r.allowed;
    ++c_.windows;
    c_.worst_excess = std::max(c_.worst_excess, r.excess());
    c_.worst_ratio = std::max(c_.worst_ratio, (r.dv - rhs) / r.tolerance);
    if (std::abs(rhs) > 10.0 * r.tolerance)
      c_.worst_relative = std::max(c_.worst_relative, (r.dv - rhs) / std::abs(rhs));
    if (r.violated) {
      ++c_.violations;
      if (!prev_violated_) ++c_.events;
    }
    prev_violated_ = r.violated;
    return r;
  }

  [[nodiscard]] const DissipationCounters& counters() const noexcept { return c_; }

 private:
  struct Entry {
    double t = 0, v = 0, g = 0, unmodelled = 0, d2v = 0, allowance = 0;
    double cum_g = 0, cum_unmodelled = 0, cum_quad = 0;
  };
  [[nodiscard]] const Entry& at(std::size_t i) const noexcept { return ring_[(head_ + i) % ring_.size()]; }
  [[nodiscard]] const Entry& back() const noexcept { return at(size_ - 1); }

  DissipationConfig cfg_;
  std::vector<Entry> ring_;
  std::size_t head_ = 0, size_ = 0;
  bool prev_violated_ = false;
  DissipationCounters c_;
};

}  // namespace teleop::monitor
