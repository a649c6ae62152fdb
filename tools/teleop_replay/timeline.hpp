// The replay's clock: a message logged at t is published at base + (t - window_start) / rate
// (CLOCK_MONOTONIC deadlines), and the stamps it carries move onto CLOCK_REALTIME with it, so a
// live peer sees a fresh stream with the recorded spacing and ages; a pause or a step moves both.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace teleop::replay {

class Timeline {
 public:
  Timeline(std::uint64_t window_start_ns, double rate, std::int64_t mono_base_ns, std::int64_t real_base_ns) noexcept
      : window_start_(window_start_ns), rate_(rate), mono_base_(mono_base_ns), real_base_(real_base_ns) {}

  // CLOCK_MONOTONIC instant at which a message logged at `log_ns` is published.
  [[nodiscard]] std::int64_t deadline(std::uint64_t log_ns) const noexcept { return mono_base_ + scaled(log_ns); }
  // A stamp carried by a message logged at `log_ns`, on the replay's wall clock: the message's
  // replay instant minus the age the stamp had when it was recorded. The age (the recorded
  // one-way delay, what a receiver's staleness check sees) is kept exactly; the spacing follows
  // the replay's schedule. 0 stays 0 (an unset stamp, e.g. a ClockSync field not filled yet).
  [[nodiscard]] std::int64_t restamp(std::int64_t stamp_ns, std::uint64_t log_ns) const noexcept {
    if (stamp_ns == 0) return 0;
    return real_base_ + scaled(log_ns) + (stamp_ns - static_cast<std::int64_t>(log_ns));
  }
  // Pauses, steps and the next loop pass move the whole timeline later by `ns`.
  void shift(std::int64_t ns) noexcept {
    mono_base_ += ns;
    real_base_ += ns;
  }
  // Replay time (s) of a recorded instant, for progress lines.
  [[nodiscard]] double replay_s(std::uint64_t log_ns) const noexcept {
    return static_cast<double>(scaled(log_ns)) * 1e-9;
  }
  [[nodiscard]] double rate() const noexcept { return rate_; }
  [[nodiscard]] std::uint64_t window_start() const noexcept { return window_start_; }

 private:
  [[nodiscard]] std::int64_t scaled(std::uint64_t log_ns) const noexcept {
    const std::int64_t d = log_ns >= window_start_ ? static_cast<std::int64_t>(log_ns - window_start_)
                                                   : -static_cast<std::int64_t>(window_start_ - log_ns);
    return scaled_signed(d);
  }
  [[nodiscard]] std::int64_t scaled_signed(std::int64_t d) const noexcept {
    if (rate_ == 1.0) return d;  // exact: the recorded spacing to the nanosecond
    return static_cast<std::int64_t>(std::llround(static_cast<double>(d) / rate_));
  }
  std::uint64_t window_start_;
  double rate_;
  std::int64_t mono_base_;
  std::int64_t real_base_;
};

// Sequence numbers of one published topic: a live reader's SeqTracker drops a seq at or below
// the last one it saw from our writer, so wherever the recorded seq does not increase (the next
// loop pass, a recorded writer that restarted) the stream continues at last + 1.
class SeqContinuation {
 public:
  [[nodiscard]] std::uint64_t map(std::uint64_t seq) noexcept {
    if (have_last_ && seq <= last_in_) {
      offset_ = last_out_ + 1 - seq;  // unsigned wrap is intended: seq + offset = last_out + 1
      ++rebased_;
    }
    last_in_ = seq;
    last_out_ = seq + offset_;
    have_last_ = true;
    return last_out_;
  }
  [[nodiscard]] std::uint64_t rebased() const noexcept { return rebased_; }

 private:
  std::uint64_t offset_ = 0;
  std::uint64_t last_in_ = 0;
  std::uint64_t last_out_ = 0;
  std::uint64_t rebased_ = 0;
  bool have_last_ = false;
};

}  // namespace teleop::replay
