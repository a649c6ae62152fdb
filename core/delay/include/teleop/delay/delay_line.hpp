// A delay line: samples go in with their send time, come out at their release time
// (decided by a LinkModel), in release order. Fixed capacity, a binary min-heap over a
// buffer allocated at construction; push/pop never allocate. Ties release in push order.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "teleop/delay/link_model.hpp"
#include "teleop/delay/stats.hpp"

namespace teleop::delay {

enum class PushResult : std::uint8_t { kQueued, kLost, kQueueDrop, kOverflow };

template <typename T>
struct Released {
  T sample;
  std::int64_t send_ns = 0;
  std::int64_t release_ns = 0;
  bool duplicate = false;  // the second copy of a duplicated sample
};

template <typename T>
class DelayLine {
 public:
  DelayLine(const LinkProfile& profile, std::size_t capacity, double hist_bin_s = 20e-6, std::size_t hist_bins = 100000)
      : model_(profile), heap_(capacity), delay_hist_(hist_bin_s, hist_bins) {}

  // T must be copy-assignable without allocating (plain data, fixed-capacity Eigen types).
  [[nodiscard]] PushResult push(std::int64_t send_ns, const T& sample, std::size_t bytes = 0) noexcept {
    ++counters_.sent;
    const Verdict v = model_.on_send(send_ns, bytes);
    if (v.fate == Fate::kLost) {
      ++counters_.lost;
      return PushResult::kLost;
    }
    if (v.fate == Fate::kQueueDrop) {
      ++counters_.queue_dropped;
      return PushResult::kQueueDrop;
    }
    if (size_ + static_cast<std::size_t>(v.copies) > heap_.size()) {
      ++counters_.overflow;
      return PushResult::kOverflow;
    }
    if (v.order_clamped) ++counters_.order_clamped;
    for (int c = 0; c < v.copies; ++c) insert(Entry{v.release_ns[c], next_seq_++, c == 1, send_ns, sample});
    if (v.copies == 2) ++counters_.duplicated;
    return PushResult::kQueued;
  }

  // Earliest release time pending, if any.
  [[nodiscard]] std::optional<std::int64_t> next_release_ns() const noexcept {
    if (size_ == 0) return std::nullopt;
    return heap_[0].release_ns;
  }

  // The next sample whose release time is <= now_ns, if any. Call repeatedly to drain.
  [[nodiscard]] std::optional<Released<T>> pop(std::int64_t now_ns) noexcept {
    if (size_ == 0 || heap_[0].release_ns > now_ns) return std::nullopt;
    Released<T> r{heap_[0].sample, heap_[0].send_ns, heap_[0].release_ns, heap_[0].duplicate};
    heap_[0] = std::move(heap_[size_ - 1]);
    --size_;
    sift_down(0);
    ++counters_.delivered;
    delay_hist_.add(static_cast<double>(r.release_ns - r.send_ns) * 1e-9);
    return r;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return heap_.size(); }
  [[nodiscard]] const LinkCounters& counters() const noexcept { return counters_; }
  // Scheduled delay (release - send) of every delivered sample, seconds.
  [[nodiscard]] const Histogram& delay_histogram() const noexcept { return delay_hist_; }
  [[nodiscard]] const LinkModel& model() const noexcept { return model_; }

 private:
  struct Entry {
    std::int64_t release_ns = 0;
    std::uint64_t seq = 0;
    bool duplicate = false;
    std::int64_t send_ns = 0;
    T sample{};
  };
  static bool before(const Entry& a, const Entry& b) noexcept {
    return a.release_ns < b.release_ns || (a.release_ns == b.release_ns && a.seq < b.seq);
  }
  void insert(Entry e) noexcept {
    std::size_t i = size_++;
    heap_[i] = std::move(e);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!before(heap_[i], heap_[parent])) break;
      std::swap(heap_[i], heap_[parent]);
      i = parent;
    }
  }
  void sift_down(std::size_t i) noexcept {
    for (;;) {
      const std::size_t l = 2 * i + 1, r = l + 1;
      std::size_t m = i;
      if (l < size_ && before(heap_[l], heap_[m])) m = l;
      if (r < size_ && before(heap_[r], heap_[m])) m = r;
      if (m == i) return;
      std::swap(heap_[i], heap_[m]);
      i = m;
    }
  }

  LinkModel model_;
  std::vector<Entry> heap_;
  std::size_t size_ = 0;
  std::uint64_t next_seq_ = 0;
  LinkCounters counters_;
  Histogram delay_hist_;
};

}  // namespace teleop::delay
