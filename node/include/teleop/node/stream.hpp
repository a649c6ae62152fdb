// Inbound state stream checks done by the node on top of the transport's content checks:
// per-stream sequence (duplicate / old), too-late samples (age above Tbar + margin), samples
// from the future (age below -margin: the two clocks disagree beyond the margin), and
// detection of a new peer stream (a restarted peer: new origin, later than the old one).
// A stream's origin is the stamp of its seq 1: origin = stamp - (seq - 1) * period, exact
// because stamps are nominal tick times on the sender's grid. No allocation.
#pragma once

#include <array>
#include <cstdint>

#include "teleop/transport/messages.hpp"

namespace teleop::node {

enum class StreamReject : std::uint8_t { duplicate_seq, old_seq, too_late, from_future };
inline constexpr std::size_t kStreamRejectCount = 4;
[[nodiscard]] const char* to_string(StreamReject r) noexcept;

struct StreamVerdict {
  bool accepted = false;
  bool new_stream = false;  // first sample of a (new) peer stream
  StreamReject reason = StreamReject::duplicate_seq;
  double age_s = 0.0;  // arrival - stamp (one-way delay if clocks agree)
};

class InboundStream {
 public:
  // max_age_ns: older samples are too late (Tbar of that direction + margin). max_lead_ns: a
  // sample stamped further than this in the receiver's future is rejected (the late margin:
  // a clock offset beyond it in either direction leaves nothing usable).
  InboundStream(std::int64_t period_ns, std::int64_t max_age_ns, std::int64_t max_lead_ns = INT64_MAX) noexcept
      : period_ns_(period_ns), max_age_ns_(max_age_ns), max_lead_ns_(max_lead_ns) {}

  [[nodiscard]] StreamVerdict accept(const transport::TaskSpaceState& s, std::int64_t arrival_ns) noexcept;

  [[nodiscard]] bool started() const noexcept { return started_; }
  [[nodiscard]] std::int64_t origin_ns() const noexcept { return origin_ns_; }
  [[nodiscard]] std::uint64_t last_seq() const noexcept { return last_seq_; }
  [[nodiscard]] std::uint64_t streams() const noexcept { return streams_; }
  [[nodiscard]] std::uint64_t rejected(StreamReject r) const noexcept { return rejects_[static_cast<std::size_t>(r)]; }

 private:
  std::int64_t period_ns_, max_age_ns_, max_lead_ns_;
  bool started_ = false;
  std::int64_t origin_ns_ = 0;
  std::uint64_t last_seq_ = 0;
  std::uint64_t streams_ = 0;
  std::array<std::uint64_t, kStreamRejectCount> rejects_{};
};

}  // namespace teleop::node
