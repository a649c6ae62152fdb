// The two windowed integrals of V_1 (4.11) over [t - T, t] of a sampled signal f:
//   plain(t)    = int_{t-T}^t f(sigma) dsigma
//   weighted(t) = int_{t-T}^t (sigma - t + T) f(sigma) dsigma
// f is taken piecewise linear between samples (trapezoid; exact for such f) and zero
// before the first sample (a start at rest). Incremental and O(1) per sample: running
// sums over the segments fully inside the window plus the one straddling its start,
// recomputed from the ring once per `capacity` samples so rounding cannot accumulate.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace teleop::monitor {

class WindowedIntegral {
 public:
  // capacity: samples held; needs >= window / period + 2 or the window is truncated.
  WindowedIntegral(double window_s, std::size_t capacity)
      : window_s_(window_s), buf_(std::max<std::size_t>(capacity, 3)) {}

  void reset() noexcept {
    size_ = head_ = 0;
    p_full_ = s_full_ = 0.0;
    since_recompute_ = 0;
    truncated_ = false;
  }

  // Changing the window takes effect at the next push (history is kept).
  void set_window(double window_s) noexcept { window_s_ = window_s; }
  [[nodiscard]] double window() const noexcept { return window_s_; }

  // Add f at time t (strictly increasing t).
  void push(double t, double f) noexcept {
    if (size_ == buf_.size()) {
      // Full: drop the oldest (window truncated: capacity too small for window/period).
      drop_oldest();
      truncated_ = true;
    }
    at(size_) = Sample{t, f};
    ++size_;
    if (size_ >= 3) add_segment(size_ - 2, +1.0);  // segment (n-2, n-1) is fully inside unless it straddles
    advance(t);
    if (++since_recompute_ >= buf_.size()) recompute();
    t_ = t;
    // Straddling segment (0, 1) clipped to [max(c, t0), t1].
    const double c = t - window_s_;
    p_ = p_full_;
    double s = s_full_;
    if (size_ >= 2) {
      const Sample& a = at(0);
      const Sample& b = at(1);
      const double lo = std::max(c, a.t);
      if (b.t > lo) {
        const double flo = a.f + (b.f - a.f) * (lo - a.t) / (b.t - a.t);
        p_ += seg_int(lo, flo, b.t, b.f);
        s += seg_moment(lo, flo, b.t, b.f);
      }
    }
    // int (sigma - c) f = int (sigma - ref) f - (c - ref) int f
    weighted_ = s - (c - ref_) * p_;
  }

  [[nodiscard]] double plain() const noexcept { return p_; }
  [[nodiscard]] double weighted() const noexcept { return weighted_; }
  [[nodiscard]] bool truncated() const noexcept { return truncated_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  struct Sample {
    double t = 0.0, f = 0.0;
  };
  Sample& at(std::size_t i) noexcept { return buf_[(head_ + i) % buf_.size()]; }
  static double seg_int(double a, double fa, double b, double fb) noexcept { return 0.5 * (b - a) * (fa + fb); }
  // int_a^b (sigma - ref) f, f linear from fa to fb
  [[nodiscard]] double seg_moment(double a, double fa, double b, double fb) const noexcept {
    const double L = b - a;
    return (a - ref_) * 0.5 * L * (fa + fb) + L * L * (fa / 6.0 + fb / 3.0);
  }
  // Segment (i, i+1) with i >= 1 belongs to the running sums.
  void add_segment(std::size_t i, double sign) noexcept {
    const Sample& a = at(i);
    const Sample& b = at(i + 1);
    p_full_ += sign * seg_int(a.t, a.f, b.t, b.f);
    s_full_ += sign * seg_moment(a.t, a.f, b.t, b.f);
  }
  void drop_oldest() noexcept {
    // Segment (1, 2) becomes the straddling one: leaves the running sums.
    if (size_ >= 3) add_segment(1, -1.0);
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }
  void advance(double t) noexcept {
    const double c = t - window_s_;
    while (size_ >= 2 && at(1).t <= c) drop_oldest();
    // Keep the moment reference near the window so s_full_ stays well conditioned.
    if (t - ref_ > 4.0 * window_s_ + 1.0) {
      const double new_ref = c;
      s_full_ -= (new_ref - ref_) * p_full_;
      ref_ = new_ref;
    }
  }
  void recompute() noexcept {
    since_recompute_ = 0;
    p_full_ = s_full_ = 0.0;
    for (std::size_t i = 1; i + 1 < size_; ++i) add_segment(i, +1.0);
  }

  double window_s_;
  std::vector<Sample> buf_;
  std::size_t head_ = 0, size_ = 0, since_recompute_ = 0;
  double p_full_ = 0.0, s_full_ = 0.0, ref_ = 0.0;
  double p_ = 0.0, weighted_ = 0.0, t_ = 0.0;
  bool truncated_ = false;
};

}  // namespace teleop::monitor
