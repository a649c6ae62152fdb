// Maps the motion-capture server's clock onto the host's: each frame gives one sample
// host_receive - server_transmit = offset + network latency. Latency is never negative, so
// the minimum over a sliding window estimates the offset (biased by the smallest latency,
// ~0.1 ms on a LAN) and ignores queueing spikes. Fixed storage, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace teleop::bridge {

class ClockOffsetEstimator {
 public:
  static constexpr std::size_t kWindow = 256;  // ~2 s of frames at 120 Hz

  // host_s: host receive time; server_s: server transmit time (both seconds).
  void add(double host_s, double server_s) noexcept {
    samples_[next_] = host_s - server_s;
    next_ = (next_ + 1) % kWindow;
    if (count_ < kWindow) ++count_;
    double m = samples_[0];
    for (std::size_t i = 1; i < count_; ++i) m = samples_[i] < m ? samples_[i] : m;
    offset_s_ = m;
  }
  [[nodiscard]] bool valid() const noexcept { return count_ > 0; }
  [[nodiscard]] double offset_s() const noexcept { return offset_s_; }  // host = server + offset
  [[nodiscard]] double to_host(double server_s) const noexcept { return server_s + offset_s_; }
  [[nodiscard]] std::size_t samples() const noexcept { return count_; }

 private:
  std::array<double, kWindow> samples_{};
  std::size_t next_{0};
  std::size_t count_{0};
  double offset_s_{0};
};

}  // namespace teleop::bridge
