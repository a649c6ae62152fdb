#include "teleop/node/stream.hpp"

#include <limits>

namespace teleop::node {

const char* to_string(StreamReject r) noexcept {
  switch (r) {
    case StreamReject::duplicate_seq:
      return "duplicate_seq";
    case StreamReject::old_seq:
      return "old_seq";
    case StreamReject::too_late:
      return "too_late";
    case StreamReject::from_future:
      return "from_future";
  }
  return "unknown";
}

namespace {
// stamp and seq come off the wire: saturate instead of overflowing (a garbage sample must not be UB).
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
std::int64_t sat_sub(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  return __builtin_sub_overflow(a, b, &r) ? (b < 0 ? kMax : kMin) : r;
}
std::int64_t sat_add(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  return __builtin_add_overflow(a, b, &r) ? (b > 0 ? kMax : kMin) : r;
}
}  // namespace

StreamVerdict InboundStream::accept(const transport::TaskSpaceState& s, std::int64_t arrival_ns) noexcept {
  StreamVerdict v;
  const std::int64_t age_ns = sat_sub(arrival_ns, s.stamp_ns);
  v.age_s = static_cast<double>(age_ns) * 1e-9;
  auto reject = [&](StreamReject r) {
    ++rejects_[static_cast<std::size_t>(r)];
    v.reason = r;
    return v;
  };
  if (age_ns > max_age_ns_) return reject(StreamReject::too_late);
  if (age_ns < 0 && -age_ns > max_lead_ns_) return reject(StreamReject::from_future);
  if (s.seq == 0) return reject(StreamReject::old_seq);  // streams count from 1
  std::int64_t back = 0;  // (seq - 1) * period: beyond int64 the origin is as early as it gets
  const bool huge = __builtin_mul_overflow(s.seq - 1, period_ns_, &back);
  const std::int64_t origin = huge ? kMin : sat_sub(s.stamp_ns, back);
  const std::int64_t half = period_ns_ / 2;
  if (!started_ || origin > sat_add(origin_ns_, half)) {
    // A first or a later stream (peer restarted): it replaces the old one.
    started_ = true;
    origin_ns_ = origin;
    last_seq_ = s.seq;
    ++streams_;
    v.accepted = true;
    v.new_stream = true;
    return v;
  }
  if (origin < sat_sub(origin_ns_, half)) return reject(StreamReject::old_seq);  // a stale earlier stream
  if (s.seq == last_seq_) return reject(StreamReject::duplicate_seq);
  if (s.seq < last_seq_) return reject(StreamReject::old_seq);
  last_seq_ = s.seq;
  v.accepted = true;
  return v;
}

}  // namespace teleop::node
