#include "teleop/runtime/loop_stats.hpp"

#include <algorithm>

namespace teleop::runtime {

void LoopStats::record(std::int64_t lateness_ns, std::int64_t period_ns) noexcept {
  const std::int64_t late = std::max<std::int64_t>(lateness_ns, 0);
  const auto bin = std::min<std::int64_t>(late / 1000, kBins - 1);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  sum_ns_ += static_cast<double>(late);
  max_ns_ = std::max(max_ns_, late);
  if (late > period_ns) ++overruns_;
}

double LoopStats::mean_us() const noexcept { return count_ == 0 ? 0.0 : sum_ns_ / static_cast<double>(count_) * 1e-3; }

double LoopStats::percentile_us(double q) const noexcept {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const auto target = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
  std::uint64_t seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (seen >= target) return static_cast<double>(i) + 1.0;  // upper edge of the 1 us bin
  }
  return max_us();
}

}  // namespace teleop::runtime
