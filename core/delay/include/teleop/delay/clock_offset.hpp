// NTP-style clock-offset estimation from ping-pong quadruples, so the playout buffer
// can place a peer's stamps on the local clock. Min-filter over a window: the exchange
// with the smallest error bound (half its round trip plus the clock drift since it)
// wins, so delay spikes and stale exchanges are ignored. No allocation after
// construction; add() is O(1), estimate() O(window).
//
// t1: local send, t2: remote receive, t3: remote send, t4: local receive (each on its
// own clock). offset = local - remote = ((t1 - t2) + (t4 - t3)) / 2, round trip
// delta = (t4 - t1) - (t3 - t2). Whatever the split of delta between the two directions,
// the true offset lies within offset +- delta/2 (one-way delays >= 0); a constant
// asymmetry d_fwd - d_back shifts the estimate by (d_back - d_fwd)/2 and no two-way
// method can observe it (see docs/delay.md, "residual").
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace teleop::delay {

struct ClockOffsetConfig {
  std::size_t window = 64;        // exchanges kept for the min filter
  std::size_t min_samples = 4;    // estimate reported once this many were accepted
  double max_round_trip_s = 1.0;  // exchanges slower than this are rejected outright
  double max_age_s = 30.0;        // older exchanges leave the window
  double drift_ppm = 100.0;       // clock-rate bound: uncertainty grows with the age of the chosen exchange
};

struct OffsetEstimate {
  std::int64_t offset_ns = 0;  // add to a remote stamp to get local time
  double uncertainty_s = 0.0;  // half the chosen round trip + drift since it
  double round_trip_s = 0.0;   // of the chosen exchange
  std::size_t samples = 0;     // exchanges in the window
};

enum class OffsetSampleStatus : std::uint8_t { kAccepted, kRejectedNegativeRtt, kRejectedSlow };

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(const ClockOffsetConfig& cfg = {})
      : cfg_(cfg), ring_(cfg.window > 0 ? cfg.window : 1) {}

  [[nodiscard]] OffsetSampleStatus add(std::int64_t t1, std::int64_t t2, std::int64_t t3, std::int64_t t4) noexcept {
    const std::int64_t rtt = (t4 - t1) - (t3 - t2);
    if (rtt < 0) return OffsetSampleStatus::kRejectedNegativeRtt;
    if (static_cast<double>(rtt) * 1e-9 > cfg_.max_round_trip_s) return OffsetSampleStatus::kRejectedSlow;
    // Halve each difference before adding: no overflow with epoch-sized stamps.
    const std::int64_t a = t1 - t2, b = t4 - t3;
    ring_[head_] = Exchange{a / 2 + b / 2 + ((a % 2) + (b % 2)) / 2, rtt, t4};
    head_ = (head_ + 1) % ring_.size();
    if (count_ < ring_.size()) ++count_;
    return OffsetSampleStatus::kAccepted;
  }

  // The estimate at local time now_ns, once min_samples exchanges are in the window.
  [[nodiscard]] std::optional<OffsetEstimate> estimate(std::int64_t now_ns) const noexcept {
    const Exchange* best = nullptr;
    double best_u = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      const Exchange& e = ring_[i];
      if (static_cast<double>(now_ns - e.t4) * 1e-9 > cfg_.max_age_s) continue;
      ++n;
      const double u = bound_s(e, now_ns);
      if (best == nullptr || u < best_u) {
        best = &e;
        best_u = u;
      }
    }
    if (best == nullptr || n < cfg_.min_samples) return std::nullopt;
    OffsetEstimate out;
    out.offset_ns = best->offset;
    out.round_trip_s = static_cast<double>(best->rtt) * 1e-9;
    out.uncertainty_s = best_u;
    out.samples = n;
    return out;
  }

  void reset() noexcept { count_ = head_ = 0; }

 private:
  struct Exchange {
    std::int64_t offset = 0;
    std::int64_t rtt = 0;
    std::int64_t t4 = 0;
  };
  [[nodiscard]] double bound_s(const Exchange& e, std::int64_t now_ns) const noexcept {
    const double age_s = static_cast<double>(now_ns - e.t4) * 1e-9;
    return 0.5 * static_cast<double>(e.rtt) * 1e-9 + cfg_.drift_ppm * 1e-6 * (age_s > 0.0 ? age_s : 0.0);
  }
  ClockOffsetConfig cfg_;
  std::vector<Exchange> ring_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace teleop::delay
