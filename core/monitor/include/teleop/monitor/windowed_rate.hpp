// Fraction of "bad" events (late samples, violations) among the last N observations:
// a ring of flags with a running count, O(1), no allocation after construction.
#pragma once

#include <cstdint>
#include <vector>

namespace teleop::monitor {

class WindowedRate {
 public:
  explicit WindowedRate(std::size_t window) : flags_(window > 0 ? window : 1, 0) {}

  void push(bool bad) noexcept {
    if (size_ == flags_.size()) {
      count_ -= flags_[head_];
    } else {
      ++size_;
    }
    flags_[head_] = bad ? 1 : 0;
    count_ += flags_[head_];
    head_ = (head_ + 1) % flags_.size();
  }
  void reset() noexcept {
    std::fill(flags_.begin(), flags_.end(), 0);
    head_ = size_ = count_ = 0;
  }
  [[nodiscard]] double rate() const noexcept {
    return size_ ? static_cast<double>(count_) / static_cast<double>(size_) : 0.0;
  }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  [[nodiscard]] bool full() const noexcept { return size_ == flags_.size(); }

 private:
  std::vector<std::uint8_t> flags_;
  std::size_t head_ = 0, size_ = 0, count_ = 0;
};

}  // namespace teleop::monitor
