// Playout buffer: turns the variable network delay into the constant delay Tbar_i the
// RTSBT stability proof assumes (Ch. 4.3: T_i constant, T_i <= Tbar_i). A sample stamped
// tau on the sender clock is released at local time tau + offset + Tbar_i. Samples that
// arrive after that deadline are counted as late; the gap is bridged by holding the
// last sample or by linear extrapolation. Fixed capacity, sorted by stamp; push() and
// output() never allocate.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "teleop/delay/stats.hpp"

namespace teleop::delay {

enum class BridgeMode : std::uint8_t { kHold, kExtrapolate };

struct PlayoutConfig {
  double delay_s = 0.0;    // Tbar_i: the constant delay to produce
  double period_s = 1e-3;  // the sender's sample period
  BridgeMode bridge = BridgeMode::kHold;
  double max_extrapolation_s = 0.02;  // beyond this gap, extrapolation falls back to hold
  double gap_factor = 1.5;            // a sample older than gap_factor * period at its slot = a gap
  bool interpolate = false;           // fresh output interpolated to exactly target time (needs the next sample)
  bool discard_late = false;          // late samples (after their deadline) are dropped instead of used
  double delay_slew = 0.05;           // max |d delay / dt| when the target delay changes (s per s)
  std::size_t capacity = 2048;
};

enum class PlayoutPush : std::uint8_t { kAccepted, kAcceptedLate, kDiscardedLate, kDuplicate, kOverflow };
enum class PlayoutStatus : std::uint8_t { kEmpty, kFresh, kHeld, kExtrapolated };

struct PlayoutCounters {
  std::uint64_t received = 0;
  std::uint64_t late = 0;            // arrived after their release deadline
  std::uint64_t discarded_late = 0;  // older than what was already released, or discard_late
  std::uint64_t duplicates = 0;
  std::uint64_t overflow = 0;
  std::uint64_t fresh = 0, held = 0, extrapolated = 0;  // output() results
};

struct PlayoutOutput {
  PlayoutStatus status = PlayoutStatus::kEmpty;
  std::int64_t stamp_ns = 0;       // sender stamp of the (newest) sample used
  double effective_delay_s = 0.0;  // now - (stamp + offset) of that sample, or target delay if interpolated
  double gap_s = 0.0;              // how far past the newest sample the target time is
};

// a + alpha (b - a); works for double and Eigen vectors. Replace for structured samples.
struct LinearLerp {
  template <typename T>
  void operator()(const T& a, const T& b, double alpha, T& out) const noexcept {
    out = a + alpha * (b - a);
  }
};

template <typename T, typename Lerp = LinearLerp>
class PlayoutBuffer {
 public:
  explicit PlayoutBuffer(const PlayoutConfig& cfg, Lerp lerp = {})
      : cfg_(cfg),
        lerp_(lerp),
        buf_(cfg.capacity > 0 ? cfg.capacity : 1),
        delay_s_(cfg.delay_s),
        target_delay_s_(cfg.delay_s),
        late_hist_(10e-6, 20000) {}

  // Clock offset local - remote (ClockOffsetEstimator::offset_ns).
  void set_offset_ns(std::int64_t offset_ns) noexcept { offset_ns_ = offset_ns; }
  // New Tbar_i; reached at cfg.delay_slew so the output time base has no jump.
  void set_target_delay_s(double d) noexcept { target_delay_s_ = std::max(0.0, d); }
  [[nodiscard]] double delay_s() const noexcept { return delay_s_; }

  PlayoutPush push(std::int64_t stamp_ns, std::int64_t arrival_ns, const T& sample) noexcept {
    ++counters_.received;
    const bool late = arrival_ns > deadline_ns(stamp_ns);
    if (late) ++counters_.late;
    if ((have_current_ && stamp_ns <= cur_stamp_) || (late && cfg_.discard_late)) {
      if (have_current_ && stamp_ns == cur_stamp_) {
        ++counters_.duplicates;
        return PlayoutPush::kDuplicate;
      }
      ++counters_.discarded_late;
      return PlayoutPush::kDiscardedLate;
    }
    // Sorted insert from the back: arrivals are nearly in order, so this is O(1) typically.
    std::size_t i = size_;
    while (i > 0 && at(i - 1).stamp > stamp_ns) --i;
    if (i > 0 && at(i - 1).stamp == stamp_ns) {
      ++counters_.duplicates;
      return PlayoutPush::kDuplicate;
    }
    if (size_ == buf_.size()) {
      ++counters_.overflow;
      return PlayoutPush::kOverflow;
    }
    for (std::size_t j = size_; j > i; --j) at(j) = at(j - 1);
    at(i) = Slot{stamp_ns, sample};
    ++size_;
    return late ? PlayoutPush::kAcceptedLate : PlayoutPush::kAccepted;
  }

  // The sample due at local time now_ns, written to out (unchanged when kEmpty).
  PlayoutOutput output(std::int64_t now_ns, T& out) noexcept {
    slew_delay(now_ns);
    const std::int64_t target = now_ns - offset_ns_ - static_cast<std::int64_t>(delay_s_ * 1e9);
    while (size_ > 0 && at(0).stamp <= target) {
      prev_ = current_;
      prev_stamp_ = cur_stamp_;
      have_prev_ = have_current_;
      current_ = at(0).sample;
      cur_stamp_ = at(0).stamp;
      have_current_ = true;
      head_ = (head_ + 1) % buf_.size();
      --size_;
    }
    PlayoutOutput o;
    if (!have_current_) return o;
    o.stamp_ns = cur_stamp_;
    o.gap_s = static_cast<double>(target - cur_stamp_) * 1e-9;
    o.effective_delay_s = static_cast<double>(now_ns - offset_ns_ - cur_stamp_) * 1e-9;
    if (o.gap_s <= cfg_.gap_factor * cfg_.period_s) {
      o.status = PlayoutStatus::kFresh;
      ++counters_.fresh;
      if (cfg_.interpolate && size_ > 0 && at(0).stamp > cur_stamp_) {
        const double alpha = static_cast<double>(target - cur_stamp_) / static_cast<double>(at(0).stamp - cur_stamp_);
        lerp_(current_, at(0).sample, alpha, out);
        o.effective_delay_s = delay_s_;
      } else {
        out = current_;
      }
      late_hist_.add(o.effective_delay_s - delay_s_);
      return o;
    }
    if (cfg_.bridge == BridgeMode::kExtrapolate && have_prev_ && cur_stamp_ > prev_stamp_ &&
        o.gap_s <= cfg_.max_extrapolation_s) {
      const double alpha = static_cast<double>(target - prev_stamp_) / static_cast<double>(cur_stamp_ - prev_stamp_);
      lerp_(prev_, current_, alpha, out);
      o.status = PlayoutStatus::kExtrapolated;
      ++counters_.extrapolated;
      return o;
    }
    out = current_;
    o.status = PlayoutStatus::kHeld;
    ++counters_.held;
    return o;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] const PlayoutCounters& counters() const noexcept { return counters_; }
  // Effective delay minus Tbar_i of every fresh output (10 us bins up to 0.2 s).
  [[nodiscard]] const Histogram& excess_delay_histogram() const noexcept { return late_hist_; }
  // Late samples / received, since start.
  [[nodiscard]] double late_fraction() const noexcept {
    return counters_.received ? static_cast<double>(counters_.late) / static_cast<double>(counters_.received) : 0.0;
  }

 private:
  struct Slot {
    std::int64_t stamp = 0;
    T sample{};
  };
  Slot& at(std::size_t i) noexcept { return buf_[(head_ + i) % buf_.size()]; }
  [[nodiscard]] std::int64_t deadline_ns(std::int64_t stamp) const noexcept {
    return stamp + offset_ns_ + static_cast<std::int64_t>(delay_s_ * 1e9);
  }
  void slew_delay(std::int64_t now_ns) noexcept {
    if (have_now_ && delay_s_ != target_delay_s_) {
      const double step = cfg_.delay_slew * static_cast<double>(now_ns - last_now_ns_) * 1e-9;
      delay_s_ = target_delay_s_ > delay_s_ ? std::min(target_delay_s_, delay_s_ + step)
                                            : std::max(target_delay_s_, delay_s_ - step);
    } else if (!have_now_) {
      delay_s_ = target_delay_s_;
    }
    last_now_ns_ = now_ns;
    have_now_ = true;
  }

  PlayoutConfig cfg_;
  Lerp lerp_;
  std::vector<Slot> buf_;
  std::size_t head_ = 0, size_ = 0;
  std::int64_t offset_ns_ = 0;
  double delay_s_;
  double target_delay_s_;
  std::int64_t last_now_ns_ = 0;
  bool have_now_ = false;
  T current_{}, prev_{};
  std::int64_t cur_stamp_ = 0, prev_stamp_ = 0;
  bool have_current_ = false, have_prev_ = false;
  PlayoutCounters counters_;
  Histogram late_hist_;
};

}  // namespace teleop::delay
