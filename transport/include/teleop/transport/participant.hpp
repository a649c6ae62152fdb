// The vendor-neutral transport: a Participant (Fast DDS or Cyclone DDS, chosen at run time)
// makes typed Writer<T> / Reader<T> over the plain structs of messages.hpp.
// Reader<T>::try_take() is what the 1 kHz loop calls: a lock-free pop from a ring that the
// vendor's listener thread fills with validated samples, each stamped with its arrival
// (Sample<T>); it never blocks and never allocates.
#pragma once

#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/events.hpp"
#include "teleop/transport/messages.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/sample.hpp"
#include "teleop/transport/spsc_ring.hpp"
#include "teleop/transport/validation.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace teleop::transport {

namespace detail {
// Polls a matched counter (start-up / diagnostics, not the loop).
[[nodiscard]] bool wait_for_count(const std::atomic<std::int32_t>& n, std::int32_t min_count,
                                  std::chrono::milliseconds timeout);
}  // namespace detail

struct ReaderOptions {
  ValidationRules rules;
  // false: samples go only to the on_sample callback (e.g. an echo), not to the ring.
  bool queue = true;
  // What the ring's Sample<T>::arrival_ns is read from (default CLOCK_MONOTONIC).
  ArrivalClock arrival_clock;
};

// How many samples a reader's ring holds before it rejects (queue_full): 64 for topics the loop
// takes every tick or keeps the newest of; 1024 (a second at 1 kHz) where a stall of the taker
// must not lose a stream (the node's peer states, the relay).
inline constexpr std::size_t kReaderDepth = 64;

template <class T>
class Writer {
 public:
  Writer(Writer&&) noexcept = default;
  Writer& operator=(Writer&& o) noexcept {
    impl_.reset();  // stop the old vendor endpoint before what its callbacks use goes away
    core_ = std::move(o.core_);
    shared_ = std::move(o.shared_);
    impl_ = std::move(o.impl_);
    return *this;
  }
  // Sends one sample. Fixed-size types do not allocate; the vendor takes its own internal locks.
  [[nodiscard]] bool write(const T& msg) noexcept { return impl_->write(&msg); }
  [[nodiscard]] std::int32_t matched() const noexcept { return shared_->counters.matched.load(); }
  // True once at least `min_count` readers matched; false (no exception) on timeout.
  [[nodiscard]] bool wait_for_match(std::chrono::milliseconds timeout, std::int32_t min_count = 1) const {
    return detail::wait_for_count(shared_->counters.matched, min_count, timeout);
  }
  [[nodiscard]] const EndpointCounters& counters() const noexcept { return shared_->counters; }
  [[nodiscard]] const std::string& topic() const noexcept { return shared_->topic; }

 private:
  friend class Participant;
  Writer(std::shared_ptr<detail::ParticipantCore> core, std::unique_ptr<detail::EndpointShared> shared)
      : core_(std::move(core)), shared_(std::move(shared)) {}
  // Destroyed in reverse order: vendor endpoint first, then what its callbacks touch.
  std::shared_ptr<detail::ParticipantCore> core_;
  std::unique_ptr<detail::EndpointShared> shared_;
  std::unique_ptr<detail::BackendWriter> impl_;
};

namespace detail {
// Validates each sample on the vendor thread and hands it to the ring and/or the callback.
template <class T, std::size_t Depth>
class ReaderCore final : public SampleSink {
 public:
  ReaderCore(ReaderOptions opts, std::function<void(const T&)> cb) : opts_(opts), on_sample_(std::move(cb)) {}

  void on_sample(const void* plain, std::uint64_t writer_id) noexcept override {
    const std::int64_t arrival_ns = opts_.arrival_clock();  // first: before the lock and the checks
    const T& msg = *static_cast<const T*>(plain);
    // Serialises vendor threads only (a vendor may deliver on several); the loop never takes it.
    std::lock_guard lock(producer_mutex_);
    if (auto bad = check_content(msg, opts_.rules)) return reject(*bad);
    if (opts_.rules.check_seq) {
      if (auto seq = sequence_of(msg)) {
        if (auto bad = seqs_.accept(writer_id, *seq)) return reject(*bad);
      }
    }
    rejects_.accepted.fetch_add(1, std::memory_order_relaxed);
    if (on_sample_) on_sample_(msg);
    if (opts_.queue && !ring_.try_push(Sample<T>{msg, arrival_ns})) reject(RejectReason::queue_full);
  }
  SpscRing<Sample<T>, Depth> ring_;
  RejectCounters rejects_;

 private:
  void reject(RejectReason r) noexcept {
    rejects_.by_reason[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  }
  ReaderOptions opts_;
  std::function<void(const T&)> on_sample_;
  std::mutex producer_mutex_;
  SeqTracker seqs_;
};
}  // namespace detail

template <class T, std::size_t Depth = kReaderDepth>
class Reader {
 public:
  Reader(Reader&&) noexcept = default;
  Reader& operator=(Reader&& o) noexcept {
    impl_.reset();  // stop the old vendor endpoint before what its callbacks use goes away
    pcore_ = std::move(o.pcore_);
    shared_ = std::move(o.shared_);
    core_ = std::move(o.core_);
    impl_ = std::move(o.impl_);
    return *this;
  }
  // Loop side: oldest validated sample with its arrival, if any. Lock-free, no allocation, never blocks.
  [[nodiscard]] bool try_take(Sample<T>& out) noexcept { return core_->ring_.try_pop(out); }
  [[nodiscard]] bool try_take(T& out) noexcept {
    return core_->ring_.try_consume([&out](const Sample<T>& s) { out = s.msg; });
  }
  // Loop side: drains the ring and keeps the newest; false when nothing was queued.
  [[nodiscard]] bool take_latest(T& out) noexcept {
    return core_->ring_.consume_latest([&out](const Sample<T>& s) { out = s.msg; });
  }
  // Samples queued and not yet taken (the taker's view; the listener may be adding one).
  [[nodiscard]] std::size_t pending() const noexcept { return core_->ring_.size(); }
  [[nodiscard]] std::int32_t matched() const noexcept { return shared_->counters.matched.load(); }
  [[nodiscard]] bool wait_for_match(std::chrono::milliseconds timeout, std::int32_t min_count = 1) const {
    return detail::wait_for_count(shared_->counters.matched, min_count, timeout);
  }
  [[nodiscard]] const EndpointCounters& counters() const noexcept { return shared_->counters; }
  [[nodiscard]] const RejectCounters& rejects() const noexcept { return core_->rejects_; }
  [[nodiscard]] const std::string& topic() const noexcept { return shared_->topic; }

 private:
  friend class Participant;
  Reader(std::shared_ptr<detail::ParticipantCore> pc, std::unique_ptr<detail::EndpointShared> shared,
         std::unique_ptr<detail::ReaderCore<T, Depth>> core)
      : pcore_(std::move(pc)), shared_(std::move(shared)), core_(std::move(core)) {}
  std::shared_ptr<detail::ParticipantCore> pcore_;
  std::unique_ptr<detail::EndpointShared> shared_;
  std::unique_ptr<detail::ReaderCore<T, Depth>> core_;
  std::unique_ptr<detail::BackendReader> impl_;  // destroyed first: no callback after this
};

class Participant {
 public:
  // Creates the vendor participant. Throws TransportError with the vendor's reason.
  explicit Participant(const ParticipantOptions& opts);

  // Every QoS policy comes from `qos` (normally QosProfile::at(class)); nothing is left to the
  // vendor's defaults. Throws TransportError when the vendor refuses.
  template <class T>
  [[nodiscard]] Writer<T> make_writer(const std::string& topic, const TopicQos& qos) {
    Writer<T> w(core_, make_shared_state(topic));
    w.impl_ = core_->backend->create_writer(detail::MessageTypeOf<T>::value, topic, qos, *w.shared_);
    return w;
  }
  // on_sample, when given, runs on the vendor thread for each accepted sample (not for the loop).
  template <class T, std::size_t Depth = kReaderDepth>
  [[nodiscard]] Reader<T, Depth> make_reader(const std::string& topic, const TopicQos& qos, ReaderOptions opts = {},
                                             std::function<void(const T&)> on_sample = {}) {
    Reader<T, Depth> r(core_, make_shared_state(topic),
                       std::make_unique<detail::ReaderCore<T, Depth>>(opts, std::move(on_sample)));
    r.impl_ = core_->backend->create_reader(detail::MessageTypeOf<T>::value, topic, qos, *r.shared_, *r.core_);
    return r;
  }

  // Next queued event (any thread); false when none. Counters on the endpoints never lose any.
  [[nodiscard]] bool poll_event(Event& out) noexcept { return core_->events.poll(out); }
  [[nodiscard]] std::uint64_t events_dropped() const noexcept { return core_->events.dropped(); }
  [[nodiscard]] Vendor vendor() const noexcept { return core_->vendor; }
  template <class T>
  [[nodiscard]] std::string type_name() const {
    return core_->backend->type_name(detail::MessageTypeOf<T>::value);
  }

 private:
  [[nodiscard]] std::unique_ptr<detail::EndpointShared> make_shared_state(const std::string& topic);
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace teleop::transport
