// Sampled-data chatter of the command a side sends to its actuators: the tick-to-tick
// (Nyquist) oscillation that a sampled-unstable loop shows first. A velocity feedback held over
// a period dt is stable only while K dt / m < 2 for each inertia m it acts on (docs/control.md,
// "Discrete time"); beyond it (explicit law on a small inertia, a narrow boundary layer) the
// command alternates sign tick by tick and grows. The storage checks see that only through the
// peer's terms, T_i later; this check is local and sees it within a window.
// Statistic per window of N ticks: the coherent alternation of the command's second difference,
// c = || sum_k (-1)^k (tau_k - 2 tau_{k-1} + tau_{k-2}) || / (4 N): an alternation of amplitude a
// gives exactly a; a ramp 0; a smooth command ~ |tau''| dt^2; isolated steps at random ticks (a
// lost sample, a contact) add with random signs and mostly cancel. Flagged when
// c > ratio * rms ||tau|| and c > floor. `persist` flagged windows
// in a row raise an episode (and the supervisor's "chatter" cause) until a clean window.
// O(1) per tick, no allocation after construction.
#pragma once

#include <cmath>
#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::monitor {

struct ChatterConfig {
  bool enabled = true;
  std::size_t window = 50;  // ticks per window (50 ms at 1 kHz)
  double ratio = 0.1;       // alternation amplitude / rms command that counts as chatter (nominal runs <= 0.07)
  double floor = 1e-6;      // N m: below this amplitude nothing is chatter (rounding, a resting arm)
  std::size_t persist = 2;  // flagged windows in a row before it is an episode
};

struct ChatterCounters {
  std::uint64_t windows = 0, flagged = 0, episodes = 0;
  double worst_ratio = 0.0;  // max of c / rms over the windows
};

class ChatterCheck {
 public:
  explicit ChatterCheck(const ChatterConfig& cfg) : cfg_(cfg) {}

  // The command applied this tick. Returns true while an episode lasts.
  bool push(const model::VecQ& tau) noexcept {
    if (!cfg_.enabled || tau.size() == 0) return false;
    if (seen_ == 0 || prev1_.size() != tau.size()) {
      prev1_ = tau;
      prev2_ = tau;
      seen_ = 1;
      return active_;
    }
    if (seen_ >= 2) {
      if (n_ == 0) alt_.setZero(tau.size());
      const double sign = (n_ % 2) ? -1.0 : 1.0;
      alt_.noalias() += sign * (tau - 2.0 * prev1_ + prev2_);
      sq_sum_ += tau.squaredNorm();
      ++n_;
    }
    ++seen_;
    prev2_ = prev1_;
    prev1_ = tau;
    if (n_ < cfg_.window) return active_;
    const double c = alt_.norm() / (4.0 * static_cast<double>(n_));
    const double rms = std::sqrt(sq_sum_ / static_cast<double>(n_));
    const double ratio = rms > 0.0 ? c / rms : 0.0;
    ++c_.windows;
    if (std::isfinite(ratio)) c_.worst_ratio = std::max(c_.worst_ratio, ratio);
    const bool flagged = c > cfg_.floor && c > cfg_.ratio * rms;
    if (flagged) {
      ++c_.flagged;
      ++run_;
      if (run_ >= cfg_.persist && !active_) {
        active_ = true;
        ++c_.episodes;
      }
    } else {
      run_ = 0;
      active_ = false;
    }
    sq_sum_ = 0.0;
    n_ = 0;
    return active_;
  }

  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] const ChatterCounters& counters() const noexcept { return c_; }
  [[nodiscard]] const ChatterConfig& config() const noexcept { return cfg_; }

 private:
  ChatterConfig cfg_;
  ChatterCounters c_;
  model::VecQ prev1_, prev2_, alt_;
  std::size_t seen_ = 0, n_ = 0, run_ = 0;
  double sq_sum_ = 0.0;
  bool active_ = false;
};

}  // namespace teleop::monitor
