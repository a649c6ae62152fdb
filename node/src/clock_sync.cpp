#include "teleop/node/clock_sync.hpp"

#include <atomic>
#include <chrono>
#include <ctime>
#include <mutex>
#include <thread>

#include "teleop/transport/topics.hpp"

namespace teleop::node {

namespace {
std::int64_t read_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

transport::ReaderOptions from(transport::Role role) {
  transport::ReaderOptions ro;
  ro.rules.expected_role = role;
  ro.queue = false;  // handled on the listener thread, nothing queued
  return ro;
}
}  // namespace

SessionClock::SessionClock() noexcept {
  // The pair read as close together as the calls allow: the smallest gap of a few tries.
  std::int64_t best = INT64_MAX;
  for (int i = 0; i < 5; ++i) {
    const std::int64_t m0 = read_ns(CLOCK_MONOTONIC);
    const std::int64_t r = read_ns(CLOCK_REALTIME);
    const std::int64_t m1 = read_ns(CLOCK_MONOTONIC);
    if (m1 - m0 < best) {
      best = m1 - m0;
      anchor_ns_ = r - (m0 + (m1 - m0) / 2);
    }
  }
}

void SessionClock::set_drift_ppm(double ppm) noexcept {
  drift_from_ns_.store(read_ns(CLOCK_MONOTONIC), std::memory_order_relaxed);
  drift_ppm_.store(ppm, std::memory_order_relaxed);
}

std::int64_t SessionClock::local_at(std::int64_t monotonic_ns) const noexcept {
  std::int64_t t = monotonic_ns + anchor_ns_ + shift_ns();
  const double ppm = drift_ppm_.load(std::memory_order_relaxed);
  if (ppm != 0.0)
    t += static_cast<std::int64_t>(static_cast<double>(monotonic_ns - drift_from_ns_.load(std::memory_order_relaxed)) *
                                   ppm * 1e-6);
  return t;
}

std::int64_t SessionClock::local_ns() const noexcept { return local_at(read_ns(CLOCK_MONOTONIC)); }
std::int64_t SessionClock::now_ns() const noexcept { return local_ns() - offset_ns(); }

ClockServer::ClockServer(transport::Participant& part, const transport::TopicQos& qos, const SessionClock& clock)
    : clock_(clock),
      writer_(part.make_writer<transport::ClockSync>(transport::topics::kClockReply, qos)),
      reader_(part.make_reader<transport::ClockSync>(
          transport::topics::kClockRequest, qos, from(transport::Role::leader), [this](const transport::ClockSync& rq) {
            transport::ClockSync r = rq;
            r.role = transport::Role::follower;
            r.t2_ns = clock_.now_ns();
            r.t3_ns = clock_.now_ns();
            if (writer_.write(r)) answered_.fetch_add(1, std::memory_order_relaxed);
          })) {}

ClockProbeResult probe_clock_offset(transport::Participant& part, const transport::TopicQos& qos,
                                    const SessionClock& clock, int exchanges, double rate_hz, double timeout_s) {
  ClockProbeResult res;
  std::atomic<std::uint64_t> replies{0}, rejected{0};
  delay::ClockOffsetConfig cfg;
  cfg.window = static_cast<std::size_t>(exchanges > 4 ? exchanges : 4);
  delay::ClockOffsetEstimator est(cfg);
  std::mutex m;  // the listener adds, this thread reads at the end
  auto writer = part.make_writer<transport::ClockSync>(transport::topics::kClockRequest, qos);
  auto reader = part.make_reader<transport::ClockSync>(
      transport::topics::kClockReply, qos, from(transport::Role::follower), [&](const transport::ClockSync& r) {
        const std::int64_t t4 = clock.local_ns();
        std::lock_guard lock(m);
        if (est.add(r.t1_ns, r.t2_ns, r.t3_ns, t4) == delay::OffsetSampleStatus::kAccepted)
          ++replies;
        else
          ++rejected;
      });
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while ((writer.matched() == 0 || reader.matched() == 0) && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (writer.matched() == 0 || reader.matched() == 0) return res;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the reply path's discovery settles too
  const auto period =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < exchanges; ++i) {
    transport::ClockSync rq{};
    rq.role = transport::Role::leader;
    rq.id = static_cast<std::uint64_t>(i + 1);
    rq.t1_ns = clock.local_ns();
    if (writer.write(rq)) ++res.requests;
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last replies
  {
    std::lock_guard lock(m);
    res.estimate = est.estimate(clock.local_ns());
  }
  res.replies = replies.load();
  res.rejected = rejected.load();
  return res;  // a reply still arriving touches only est, m and the atomics, which outlive the reader
}

}  // namespace teleop::node
