// Vendor-neutral pieces of the transport: names, the event sink, the participant front end.
#include "teleop/transport/participant.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace teleop::transport {

const char* to_string(Vendor v) noexcept { return v == Vendor::fastdds ? "fastdds" : "cyclonedds"; }

std::optional<Vendor> parse_vendor(std::string_view name) noexcept {
  if (name == "fastdds") return Vendor::fastdds;
  if (name == "cyclonedds") return Vendor::cyclonedds;
  return std::nullopt;
}

bool fastdds_shm_enabled(const ParticipantOptions& o) noexcept {
  if (o.fastdds_shm) return *o.fastdds_shm;
  const char* env = std::getenv("TELEOP_FASTDDS_SHM");
  return env != nullptr && std::strcmp(env, "1") == 0;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void set_model_name(SessionAnnounce& a, const char* name) noexcept {
  a.model_name.fill('\0');
  if (name != nullptr) std::strncpy(a.model_name.data(), name, kModelNameMax);
}

const char* to_string(EventKind k) noexcept {
  switch (k) {
    case EventKind::writer_matched:
      return "writer_matched";
    case EventKind::writer_unmatched:
      return "writer_unmatched";
    case EventKind::reader_matched:
      return "reader_matched";
    case EventKind::reader_unmatched:
      return "reader_unmatched";
    case EventKind::offered_deadline_missed:
      return "offered_deadline_missed";
    case EventKind::requested_deadline_missed:
      return "requested_deadline_missed";
    case EventKind::liveliness_lost:
      return "liveliness_lost";
    case EventKind::liveliness_changed:
      return "liveliness_changed";
    case EventKind::offered_incompatible_qos:
      return "offered_incompatible_qos";
    case EventKind::requested_incompatible_qos:
      return "requested_incompatible_qos";
    case EventKind::sample_lost:
      return "sample_lost";
  }
  return "unknown";
}

namespace detail {

const char* policy_name(Vendor vendor, std::uint32_t id) noexcept {
  // 0..22 are the DDS specification's ids, shared by both vendors; above, each has its own.
  static constexpr const char* kStandard[] = {"INVALID",
                                              "USER_DATA",
                                              "DURABILITY",
                                              "PRESENTATION",
                                              "DEADLINE",
                                              "LATENCY_BUDGET",
                                              "OWNERSHIP",
                                              "OWNERSHIP_STRENGTH",
                                              "LIVELINESS",
                                              "TIME_BASED_FILTER",
                                              "PARTITION",
                                              "RELIABILITY",
                                              "DESTINATION_ORDER",
                                              "HISTORY",
                                              "RESOURCE_LIMITS",
                                              "ENTITY_FACTORY",
                                              "WRITER_DATA_LIFECYCLE",
                                              "READER_DATA_LIFECYCLE",
                                              "TOPIC_DATA",
                                              "GROUP_DATA",
                                              "TRANSPORT_PRIORITY",
                                              "LIFESPAN",
                                              "DURABILITY_SERVICE"};
  if (id < std::size(kStandard)) return kStandard[id];
  if (vendor == Vendor::cyclonedds) {
    switch (id) {
      case 23:
        return "PROPERTY";
      case 24:
        return "TYPE_CONSISTENCY";
      case 25:
        return "DATA_REPRESENTATION";
      default:
        return "VENDOR_SPECIFIC";
    }
  }
  switch (id) {
    case 23:
      return "DATA_REPRESENTATION";
    case 24:
      return "TYPE_CONSISTENCY";
    default:
      return "VENDOR_SPECIFIC";
  }
}

void EventSink::raise(EndpointShared& ep, EventKind kind, std::int32_t current, std::int32_t change,
                      const char* policy) noexcept {
  ep.counters.by_kind[static_cast<std::size_t>(kind)].fetch_add(1, std::memory_order_relaxed);
  Event e;
  e.kind = kind;
  e.stamp_ns = monotonic_ns();
  e.current_count = current;
  e.change = change;
  std::strncpy(e.topic.data(), ep.topic.c_str(), e.topic.size() - 1);
  if (policy != nullptr) std::strncpy(e.policy.data(), policy, e.policy.size() - 1);
  if (!queue_.try_push(e)) dropped_.fetch_add(1, std::memory_order_relaxed);
  if (on_event_) on_event_(e);
}

bool wait_for_count(const std::atomic<std::int32_t>& n, std::int32_t min_count, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (n.load(std::memory_order_acquire) >= min_count) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace detail

Participant::Participant(const ParticipantOptions& opts)
    : core_(std::make_shared<detail::ParticipantCore>(opts.on_event)) {
  core_->vendor = opts.vendor;
  core_->backend = opts.vendor == Vendor::fastdds ? detail::make_fastdds_participant(opts)
                                                  : detail::make_cyclonedds_participant(opts);
}

std::unique_ptr<detail::EndpointShared> Participant::make_shared_state(const std::string& topic) {
  auto s = std::make_unique<detail::EndpointShared>();
  s->topic = topic;
  s->events = &core_->events;
  return s;
}

}  // namespace teleop::transport
