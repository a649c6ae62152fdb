// Bounded single-producer single-consumer ring: the hand-off from a DDS listener thread to the
// 1 kHz loop. Lock-free, no allocation after construction; push fails (and the caller counts
// the drop) when full, so the producer never waits for the loop.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <type_traits>

namespace teleop::transport {

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "ring elements are copied between threads");

 public:
  // Producer side only.
  [[nodiscard]] bool try_push(const T& v) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) return false;
    slots_[head & (N - 1)] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer side only.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    return try_consume([&out](const T& v) { out = v; });
  }
  // The oldest element handed to f(const T&) in place, then released: no copy of the whole
  // element when the caller wants a part of it.
  template <class F>
  [[nodiscard]] bool try_consume(F&& f) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    f(static_cast<const T&>(slots_[tail & (N - 1)]));
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  // Releases everything queued and hands the newest to f(const T&) in place; false when empty.
  // What the producer pushes meanwhile stays queued.
  template <class F>
  [[nodiscard]] bool consume_latest(F&& f) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    f(static_cast<const T&>(slots_[(head - 1) & (N - 1)]));
    tail_.store(head, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() noexcept { return N; }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace teleop::transport
