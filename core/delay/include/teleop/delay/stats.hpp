// Delay statistics: counters of what happened to samples and a fixed-bin histogram of
// delivered delays with percentiles. Storage is allocated once at construction; add()
// and the queries never allocate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace teleop::delay {

// Linear bins of width bin_s on [0, bins * bin_s); larger values go to an overflow bin.
// Percentiles are bin upper edges: resolution one bin. Mean and extremes are exact.
class Histogram {
 public:
  explicit Histogram(double bin_s = 20e-6, std::size_t bins = 100000) : bin_s_(bin_s), counts_(bins + 1, 0) {}

  void add(double x) noexcept {
    ++n_;
    const double d = x - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (x - mean_);
    min_ = std::min(min_, x);
    max_ = std::max(max_, x);
    const double idx = std::floor(std::max(0.0, x) / bin_s_);
    const std::size_t last = counts_.size() - 1;
    counts_[idx >= static_cast<double>(last) ? last : static_cast<std::size_t>(idx)]++;
  }

  void clear() noexcept {
    std::fill(counts_.begin(), counts_.end(), 0);
    n_ = 0;
    mean_ = m2_ = 0.0;
    min_ = std::numeric_limits<double>::infinity();
    max_ = -std::numeric_limits<double>::infinity();
  }

  [[nodiscard]] std::uint64_t count() const noexcept { return n_; }
  [[nodiscard]] double mean() const noexcept { return mean_; }
  [[nodiscard]] double stddev() const noexcept { return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0; }
  [[nodiscard]] double min() const noexcept { return min_; }
  [[nodiscard]] double max() const noexcept { return max_; }
  [[nodiscard]] double bin_width() const noexcept { return bin_s_; }

  // q in [0, 1]; the upper edge of the bin holding the q-quantile (max if it overflowed).
  [[nodiscard]] double percentile(double q) const noexcept {
    if (n_ == 0) return std::numeric_limits<double>::quiet_NaN();
    const auto target = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n_)));
    std::uint64_t acc = 0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      acc += counts_[i];
      if (acc >= std::max<std::uint64_t>(target, 1)) {
        if (i + 1 == counts_.size()) return max_;
        return std::min(max_, static_cast<double>(i + 1) * bin_s_);
      }
    }
    return max_;
  }

 private:
  double bin_s_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t n_ = 0;
  double mean_ = 0.0, m2_ = 0.0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
};

struct LinkCounters {
  std::uint64_t sent = 0;
  std::uint64_t delivered = 0;      // releases, duplicates included
  std::uint64_t lost = 0;           // loss process or trace
  std::uint64_t queue_dropped = 0;  // bandwidth queue over its limit
  std::uint64_t overflow = 0;       // delay line full
  std::uint64_t duplicated = 0;
  std::uint64_t order_clamped = 0;  // release pushed later to keep order

  [[nodiscard]] double loss_rate() const noexcept {
    return sent ? static_cast<double>(lost + queue_dropped + overflow) / static_cast<double>(sent) : 0.0;
  }
};

}  // namespace teleop::delay
