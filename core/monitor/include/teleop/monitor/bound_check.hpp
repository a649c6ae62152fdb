// Ultimate-bound check (Thm 4.1, Cor. 4.1.2): after the transient, ||z|| should stay
// within r = (k_mu + sqrt(k_mu^2 + 4 lambda_min(Q) xi)) / (2 lambda_min(Q)) (k_mu = 0
// without non-passive forces: r = sqrt(xi / lambda_min(Q))). The theorem only says
// V decreases outside that ball; trajectories settle in the smallest level set of V
// containing it, which can reach beyond r. So a violation is ||z|| > r continuously
// for longer than a dwell time, not a single excursion.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "teleop/monitor/rtsbt_params.hpp"

namespace teleop::monitor {

struct BoundConfig {
  double transient_s = 5.0;  // no check before this time
  double dwell_s = 0.5;      // outside longer than this = violation
  double margin = 1.0;       // r is multiplied by this (>= 1 loosens)
  bool with_forces = false;  // use Cor. 4.1.2 (k_mu from mu_e, mu_h) instead of Thm 4.1
};

struct BoundResult {
  bool checked = false;
  bool outside = false;
  bool violated = false;
  double radius = 0.0;
  double ratio = 0.0;  // ||z|| / radius
};

class BoundCheck {
 public:
  BoundCheck(const BoundConfig& cfg, const RtsbtParams& p) : cfg_(cfg) { set_params(p); }

  void set_params(const RtsbtParams& p) noexcept {
    RtsbtParams q = p;
    if (!cfg_.with_forces) q.mu_e = q.mu_h = 0.0;
    radius_ = cfg_.margin * ultimate_bound_radius(q);
  }

  BoundResult push(double t, double z_norm) noexcept {
    BoundResult r;
    r.radius = radius_;
    if (t < cfg_.transient_s || !std::isfinite(radius_)) {
      outside_since_ = NAN;
      return r;
    }
    r.checked = true;
    r.ratio = z_norm / radius_;
    max_ratio_ = std::max(max_ratio_, r.ratio);
    r.outside = !(z_norm <= radius_);  // NaN counts as outside
    if (!r.outside) {
      outside_since_ = NAN;
      in_violation_ = false;
      return r;
    }
    if (std::isnan(outside_since_)) outside_since_ = t;
    ++outside_samples_;
    if (t - outside_since_ >= cfg_.dwell_s) {
      r.violated = true;
      ++violations_;
      if (!in_violation_) ++events_;
      in_violation_ = true;
    }
    return r;
  }

  [[nodiscard]] double radius() const noexcept { return radius_; }
  [[nodiscard]] double max_ratio() const noexcept { return max_ratio_; }
  [[nodiscard]] std::uint64_t violations() const noexcept { return violations_; }
  [[nodiscard]] std::uint64_t events() const noexcept { return events_; }
  [[nodiscard]] std::uint64_t outside_samples() const noexcept { return outside_samples_; }

 private:
  BoundConfig cfg_;
  double radius_ = INFINITY;
  double outside_since_ = NAN;
  double max_ratio_ = 0.0;
  bool in_violation_ = false;
  std::uint64_t violations_ = 0, events_ = 0, outside_samples_ = 0;
};

}  // namespace teleop::monitor
