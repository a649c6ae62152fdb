// A received sample and when it arrived. The reader stamps it on the vendor's listener thread,
// before any queue, so a loop that polls later measures the transport's delay, not its own
// phase. The node and the relay both read these (they used to keep stamped rings of their own).
#pragma once

#include <cstdint>
#include <ctime>

namespace teleop::transport {

template <class T>
struct Sample {
  T msg;
  std::int64_t arrival_ns = 0;  // on the reader's ArrivalClock
};

// The clock a reader stamps arrivals with: CLOCK_MONOTONIC unless the caller gives its own (a
// node's session clock). A plain function pointer and a context: callable on any thread,
// allocation-free, never throws.
struct ArrivalClock {
  std::int64_t (*now)(const void* ctx) noexcept = nullptr;  // null: CLOCK_MONOTONIC
  const void* ctx = nullptr;
  [[nodiscard]] std::int64_t operator()() const noexcept {
    if (now) return now(ctx);
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
};

}  // namespace teleop::transport
