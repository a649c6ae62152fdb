// Lock-free single-producer single-consumer hand-off of the latest value (triple buffer).
// The producer (a DDS listener thread) never waits for the consumer (the 1 kHz loop) and
// vice versa; the consumer sees each published value at most once.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace teleop::runtime {

template <typename T>
class LatestSlot {
  static_assert(std::is_trivially_copyable_v<T>, "LatestSlot holds plain values");

 public:
  // Producer side.
  void publish(const T& value) noexcept {
    buffers_[back_] = value;
    // Swap the back buffer with the middle one and mark it fresh.
    const std::uint8_t prev = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }

  // Consumer side: true and *out set when a value newer than the last take arrived.
  [[nodiscard]] bool take(T* out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    *out = buffers_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  T buffers_[3]{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;   // owned by the producer
  std::uint8_t front_ = 2;  // owned by the consumer
};

}  // namespace teleop::runtime
