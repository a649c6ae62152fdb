// libFuzzer target: inbound DDS samples, from the bytes on the wire to the node's loop, as
// the Fast DDS backend delivers them (transport/src/fastdds/fastdds_backend.cpp, FastReader):
//   serialized payload (CDR, with its 4-byte encapsulation header)
//     -> the topic type's deserialize (fastdds::CheckedType over fastddsgen's type support, as
//        the backend registers it; what DataReader::take_next_sample calls; one sample object
//        per reader, reused, as FastReader's sample_)
//     -> from_wire (generated type -> plain struct)
//     -> ReaderCore::on_sample (check_content: NaN/Inf, dimension, role, range, counts; then the
//        per-writer sequence check; then the ring)
//     -> for accepted states, the node's InboundStream (staleness, duplicates, new streams) and,
//        for announcements, the session compatibility check.
// Input: byte 0 picks the rules (expected role/dimension, bound), then records
//   [type % 5][writer id][arrival delta, int16 LE in ms][length, uint16 LE][length payload bytes].
// Invariants: every sample that gets through is finite, in range, of the expected role and
// dimension, with a terminated name; no arithmetic on wire values is undefined.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fastdds/fastdds_common.hpp"  // transport/src: the backend's from_wire and generated types
#include "teleop/node/compat.hpp"
#include "teleop/node/stream.hpp"
#include "teleop/transport/participant.hpp"

namespace tr = teleop::transport;
namespace fd = teleop::transport::fastdds;
namespace gen = teleop::msg::dds_;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "\n==FUZZ FINDING== %s\n", what);
  std::abort();
}

template <std::size_t N>
bool finite_within(const std::array<double, N>& a, double bound) {
  for (double v : a)
    if (!std::isfinite(v) || std::fabs(v) > bound) return false;
  return true;
}

struct Rules {
  tr::ValidationRules r;
};

Rules rules_for(std::uint8_t b) {
  Rules out;
  out.r.expected_role = (b & 1) ? tr::Role::leader : tr::Role::follower;
  if (b & 2) out.r.expected_dim = (b & 4) ? 3 : 2;
  if (b & 8) out.r.max_abs = 100.0;  // the nodes' --max-abs default
  out.r.check_seq = (b & 16) == 0;
  return out;
}

// One reader per topic type, as a node has: the vendor's type support, the sample object it
// deserializes into (reused), and the validating sink.
template <class PubSub, class Gen, class Plain>
struct Topic {
  fd::CheckedType<PubSub> type;  // the type support the backend registers
  Gen sample;
  Plain plain;
  teleop::transport::detail::ReaderCore<Plain, teleop::transport::kReaderDepth> core;
  std::vector<Plain> delivered;
  explicit Topic(const tr::ValidationRules& r)
      : core(tr::ReaderOptions{r, true, {}}, [this](const Plain& p) { delivered.push_back(p); }) {}
  void receive(const std::uint8_t* bytes, std::size_t n, std::uint64_t writer) {
    SerializedPayload_t payload(static_cast<std::uint32_t>(n));
    if (n) std::memcpy(payload.data, bytes, n);
    payload.length = static_cast<std::uint32_t>(n);
    // Fast DDS ignores the result of deserialize (ReadTakeCommand::deserialize_sample): the
    // sample is handed on whatever it returns, so is it here.
    (void)type.deserialize(&payload, &sample);
    fd::from_wire(sample, plain);
    core.on_sample(&plain, writer);
    teleop::transport::Sample<Plain> popped;
    while (core.ring_.try_pop(popped)) {
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const Rules rules = rules_for(data[0]);
  const tr::ValidationRules& R = rules.r;
  Topic<gen::TaskSpaceState_PubSubType, gen::TaskSpaceState_, tr::TaskSpaceState> state(R);
  Topic<gen::SessionAnnounce_PubSubType, gen::SessionAnnounce_, tr::SessionAnnounce> announce(R);
  Topic<gen::MonitorReport_PubSubType, gen::MonitorReport_, tr::MonitorReport> monitor(R);
  Topic<gen::ClockSync_PubSubType, gen::ClockSync_, tr::ClockSync> clock(R);
  Topic<gen::OperatorCommand_PubSubType, gen::OperatorCommand_, tr::OperatorCommand> command(R);
  // The node's inbound stream: 1 kHz, Tbar 0.05 s + 0.1 s late margin, 0.1 s lead (session.cpp).
  teleop::node::InboundStream stream(1'000'000, 150'000'000, 100'000'000);
  // Our own announcement, for the compatibility check of the peer's.
  tr::SessionAnnounce own;
  own.role = R.expected_role == tr::Role::leader ? tr::Role::follower : tr::Role::leader;
  own.dim = 3;
  own.control_rate_hz = 1000;
  own.lambda = 1;
  tr::set_model_name(own, "elbow3_sim/spatial2_sim");

  std::int64_t arrival_ns = 1'700'000'000'000'000'000LL;  // CLOCK_REALTIME-like
  std::size_t i = 1;
  while (i + 6 <= size) {
    const std::uint8_t type = data[i] % 5;
    const std::uint64_t writer = data[i + 1];
    std::int16_t delta_ms;
    std::memcpy(&delta_ms, data + i + 2, 2);
    std::uint16_t len;
    std::memcpy(&len, data + i + 4, 2);
    i += 6;
    const std::size_t n = std::min<std::size_t>(len, size - i);
    const std::uint8_t* p = data + i;
    i += n;
    arrival_ns += static_cast<std::int64_t>(delta_ms) * 1'000'000;
    switch (type) {
      case 0:
        state.receive(p, n, writer);
        break;
      case 1:
        announce.receive(p, n, writer);
        break;
      case 2:
        monitor.receive(p, n, writer);
        break;
      case 3:
        clock.receive(p, n, writer);
        break;
      default:
        command.receive(p, n, writer);
        break;
    }
    for (const auto& s : state.delivered) {
      if (s.role != *R.expected_role || (s.dim != 2 && s.dim != 3) || (R.expected_dim && s.dim != *R.expected_dim))
        finding("state: wrong role or dimension accepted");
      if (!finite_within(s.x, R.max_abs) || !finite_within(s.xdot, R.max_abs) || !finite_within(s.force, R.max_abs))
        finding("state: non-finite or out-of-range value accepted");
      if (s.storage_count > tr::kStorageTermsMax || !std::isfinite(s.energy_in) || s.energy_in < 0)
        finding("state: bad storage count or energy accepted");
      const auto v = stream.accept(s, arrival_ns);
      if (!std::isfinite(v.age_s)) finding("state: non-finite age");
    }
    state.delivered.clear();
    for (const auto& a : announce.delivered) {
      if (std::memchr(a.model_name.data(), '\0', a.model_name.size()) == nullptr)
        finding("announce: unterminated name accepted");
      if (a.role != *R.expected_role) finding("announce: wrong role accepted");
      (void)teleop::node::check_compatible(own, a);
    }
    announce.delivered.clear();
    for (const auto& m : monitor.delivered) {
      if (m.storage_count > tr::kStorageTermsMax || !std::isfinite(m.inbound_delay_peak_s) ||
          m.inbound_delay_peak_s < 0)
        finding("monitor: bad count or delay accepted");
    }
    monitor.delivered.clear();
    for (const auto& c : clock.delivered)
      if (c.role != *R.expected_role) finding("clock: wrong role accepted");
    clock.delivered.clear();
    for (const auto& c : command.delivered)
      if (!finite_within(c.target, R.max_abs) || c.engaged > 1 || (c.dim != 2 && c.dim != 3))
        finding("command: bad sample accepted");
    command.delivered.clear();
  }
  return 0;
}
