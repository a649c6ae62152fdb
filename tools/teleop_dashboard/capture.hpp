// The DDS side of teleop_dashboard: capture readers on every teleop topic of each source (vendor,
// domain). The vendor's listener thread only stamps and copies each sample into a bounded lock-free
// queue; the server thread drains it. Nothing here touches a socket.
#pragma once

#include "sources.hpp"
#include "teleop/transport/mpmc_queue.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "topics.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace teleop::dashboard {

using Source = record_tool::Source;  // sources.hpp, shared with teleop_record

// One (source, topic): a Foxglove channel and a stream the page's statistics read.
struct Channel {
  std::uint32_t id{0};    // Foxglove channel id (index + 1)
  std::size_t source{0};  // index into the sources
  record_tool::TopicSpec spec;
  std::string topic;  // the DDS topic, prefixed "<vendor>/d<domain>/" with several sources
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> dropped{0};  // receive queue full
  std::unique_ptr<transport::CaptureReader> reader;
  bool reported_match{false};
};

// Every wire type serializes to less than this (checked at start).
inline constexpr std::size_t kMaxSampleBytes = 512;
inline constexpr std::size_t kQueueCapacity = 8192;

// A received sample on its way to the server thread. Trivially copyable for the queue.
struct Sample {
  std::uint32_t channel{0};  // index into channels()
  std::uint16_t size{0};
  std::int64_t log_ns{0};  // CLOCK_REALTIME at the listener
  std::array<std::uint8_t, kMaxSampleBytes> bytes;
  [[nodiscard]] std::span<const std::uint8_t> cdr() const noexcept { return {bytes.data(), size}; }
};

[[nodiscard]] std::int64_t realtime_ns() noexcept;

class LiveCapture {
 public:
  // Builds the channel list (no DDS yet); throws std::runtime_error on an internal size mismatch.
  LiveCapture(std::vector<Source> sources, const transport::QosProfile& qos);
  ~LiveCapture();
  LiveCapture(const LiveCapture&) = delete;
  LiveCapture& operator=(const LiveCapture&) = delete;

  // Joins every source and creates the readers. Throws transport::TransportError.
  void subscribe();
  // Pops every queued sample into f(const Sample&); returns how many.
  template <class F>
  std::size_t drain(F&& f) {
    std::size_t n = 0;
    while (queue_->try_pop(scratch_)) {
      f(scratch_);
      ++n;
    }
    return n;
  }
  // Prints "matched <topic> (<vendor> domain <n>)" once per channel when a writer first matched.
  void report_matches();

  [[nodiscard]] const std::vector<Source>& sources() const noexcept { return sources_; }
  [[nodiscard]] const std::vector<std::unique_ptr<Channel>>& channels() const noexcept { return channels_; }

 private:
  void on_sample(std::uint32_t index, const transport::CapturedSample& s) noexcept;

  std::vector<Source> sources_;
  std::vector<transport::TopicQos> qos_;  // per channel
  std::vector<std::unique_ptr<Channel>> channels_;
  std::unique_ptr<transport::MpmcQueue<Sample, kQueueCapacity>> queue_;
  std::vector<std::unique_ptr<transport::CaptureParticipant>> participants_;
  Sample scratch_{};
};

}  // namespace teleop::dashboard
