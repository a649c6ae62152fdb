// Wake-up lateness statistics of a periodic loop, kept in a fixed histogram so that
// recording a tick costs O(1) and never allocates (percentiles at 1 us resolution).
#pragma once

#include <array>
#include <cstdint>

namespace teleop::runtime {

class LoopStats {
 public:
  static constexpr int kBins = 5000;  // 0..4999 us; later wake-ups land in the last bin

  void record(std::int64_t lateness_ns, std::int64_t period_ns) noexcept;
  void record_missed(std::uint64_t n) noexcept { missed_ += n; }
  void reset() noexcept { *this = LoopStats{}; }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t missed() const noexcept { return missed_; }
  // Ticks whose lateness exceeded one period (the work of that tick started too late).
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] double max_us() const noexcept { return static_cast<double>(max_ns_) * 1e-3; }
  [[nodiscard]] double mean_us() const noexcept;
  // q in [0, 1]; resolution 1 us.
  [[nodiscard]] double percentile_us(double q) const noexcept;

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t overruns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

}  // namespace teleop::runtime
