#include "teleop/node/stream.hpp"

namespace teleop::node {

const char* to_string(StreamReject r) noexcept {
  switch (r) {
    case StreamReject::duplicate_seq: return "duplicate_seq";
    case StreamReject::old_seq: return "old_seq";
    case StreamReject::too_late: return "too_late";
  }
  return "unknown";
}

StreamVerdict InboundStream::accept(const transport::TaskSpaceState& s, std::int64_t arrival_ns) noexcept {
  StreamVerdict v;
  v.age_s = static_cast<double>(arrival_ns - s.stamp_ns) * 1e-9;
  auto reject = [&](StreamReject r) {
    ++rejects_[static_cast<std::size_t>(r)];
    v.reason = r;
    return v;
  };
  if (arrival_ns - s.stamp_ns > max_age_ns_) return reject(StreamReject::too_late);
  if (s.seq == 0) return reject(StreamReject::old_seq);  // streams count from 1
  const std::int64_t origin = s.stamp_ns - static_cast<std::int64_t>(s.seq - 1) * period_ns_;
  const std::int64_t half = period_ns_ / 2;
  if (!started_ || origin > origin_ns_ + half) {
    // A first or a later stream (peer restarted): it replaces the old one.
    started_ = true;
    origin_ns_ = origin;
    last_seq_ = s.seq;
    ++streams_;
    v.accepted = true;
    v.new_stream = true;
    return v;
  }
  if (origin < origin_ns_ - half) return reject(StreamReject::old_seq);  // a stale earlier stream
  if (s.seq == last_seq_) return reject(StreamReject::duplicate_seq);
  if (s.seq < last_seq_) return reject(StreamReject::old_seq);
  last_seq_ = s.seq;
  v.accepted = true;
  return v;
}

}  // namespace teleop::node
