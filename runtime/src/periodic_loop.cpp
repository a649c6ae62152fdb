#include "teleop/runtime/periodic_loop.hpp"

#include <cerrno>

namespace teleop::runtime {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}
}  // namespace

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

PeriodicLoop::PeriodicLoop(std::int64_t period_ns) noexcept : period_ns_(period_ns > 0 ? period_ns : 1) {}

void PeriodicLoop::set_wake_ahead_ns(std::int64_t ahead_ns) noexcept {
  ahead_ns_ = ahead_ns < 0 ? 0 : (ahead_ns >= period_ns_ ? period_ns_ / 2 : ahead_ns);
}

void PeriodicLoop::start() noexcept {
  deadline_ns_ = monotonic_ns();
  ticks_ = 0;
  stats_.reset();
}

std::int64_t PeriodicLoop::wait_next() noexcept {
  deadline_ns_ += period_ns_;
  std::int64_t now = monotonic_ns();
  if (now - deadline_ns_ >= period_ns_) {
    // Overran by whole periods: count them and re-phase instead of bursting.
    const std::int64_t behind = (now - deadline_ns_) / period_ns_;
    deadline_ns_ += behind * period_ns_;
    stats_.record_missed(static_cast<std::uint64_t>(behind));
  }
  const timespec ts = to_timespec(deadline_ns_ - ahead_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  now = monotonic_ns();
  while (now < deadline_ns_) now = monotonic_ns();  // the wake-ahead spin (none when ahead_ns_ = 0)
  const std::int64_t late = now - deadline_ns_;
  stats_.record(late, period_ns_);
  ++ticks_;
  return late;
}

}  // namespace teleop::runtime
