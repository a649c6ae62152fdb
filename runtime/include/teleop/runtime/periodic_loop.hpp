// A periodic real-time loop on absolute deadlines (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC): an overrun never shifts later ticks. Every wake-up is measured
// against its deadline so the loop can say how late it woke.
#pragma once

#include <cstdint>
#include <ctime>

#include "teleop/runtime/loop_stats.hpp"

namespace teleop::runtime {

[[nodiscard]] std::int64_t monotonic_ns() noexcept;

class PeriodicLoop {
 public:
  // period_ns > 0. The first deadline is one period after start().
  explicit PeriodicLoop(std::int64_t period_ns) noexcept;

  void start() noexcept;
  // Sleeps until the next deadline and returns the tick's wake-up lateness in ns.
  // When a tick was overrun by more than one period, the missed deadlines are counted
  // and skipped (the loop re-phases to the next future deadline: no burst of catch-up ticks).
  std::int64_t wait_next() noexcept;

  // Sleeps only until deadline - ahead_ns and spins on the clock for the rest: the timer's
  // wake-up latency (37 us p50 on the VM, bench_loop_jitter) then no longer delays the tick,
  // at the price of up to ahead_ns of busy CPU per period. 0 (default) = sleep to the deadline.
  void set_wake_ahead_ns(std::int64_t ahead_ns) noexcept;
  [[nodiscard]] std::int64_t wake_ahead_ns() const noexcept { return ahead_ns_; }

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::int64_t deadline_ns() const noexcept { return deadline_ns_; }
  [[nodiscard]] std::uint64_t ticks() const noexcept { return ticks_; }
  [[nodiscard]] const LoopStats& stats() const noexcept { return stats_; }
  LoopStats& stats() noexcept { return stats_; }

 private:
  std::int64_t period_ns_;
  std::int64_t deadline_ns_ = 0;
  std::int64_t ahead_ns_ = 0;
  std::uint64_t ticks_ = 0;
  LoopStats stats_;
};

}  // namespace teleop::runtime
