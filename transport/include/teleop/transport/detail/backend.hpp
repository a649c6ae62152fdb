// The seam between the vendor-neutral endpoints (participant.hpp) and the two backends
// (src/fastdds, src/cyclonedds). No DDS type appears here: samples cross it as pointers to the
// plain structs of messages.hpp, tagged by MessageType; conversion happens inside the backend.
#pragma once

#include "teleop/transport/events.hpp"
#include "teleop/transport/messages.hpp"
#include "teleop/transport/mpmc_queue.hpp"
#include "teleop/transport/qos.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace teleop::transport {

enum class Vendor : std::uint8_t { fastdds, cyclonedds };
[[nodiscard]] const char* to_string(Vendor v) noexcept;
[[nodiscard]] std::optional<Vendor> parse_vendor(std::string_view name) noexcept;

// Start-up failure of the vendor (participant, topic, endpoint creation).
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  Vendor vendor{Vendor::fastdds};
  int domain_id{0};
  // Fast DDS shared memory + data-sharing. nullopt: environment TELEOP_FASTDDS_SHM=1 turns it on;
  // default off (UDP only), because in containers with a private /dev/shm it fails silently
  // and across network namespaces on one host it would bypass the network.
  std::optional<bool> fastdds_shm;
  std::string name{"teleop"};
  // Called on vendor threads for every event, after it was counted and queued. Keep it short.
  std::function<void(const Event&)> on_event;
};

// The Fast DDS SHM choice after the environment is considered.
[[nodiscard]] bool fastdds_shm_enabled(const ParticipantOptions& o) noexcept;

[[nodiscard]] std::int64_t monotonic_ns() noexcept;
// CLOCK_REALTIME: the stamp of OperatorCommand (dashboard and leader may be two hosts).
[[nodiscard]] std::int64_t realtime_ns() noexcept;

namespace detail {

enum class MessageType : std::uint8_t {
  task_space_state,
  session_announce,
  monitor_report,
  clock_sync,
  operator_command
};

template <class T>
struct MessageTypeOf;
template <>
struct MessageTypeOf<TaskSpaceState> {
  static constexpr MessageType value = MessageType::task_space_state;
};
template <>
struct MessageTypeOf<SessionAnnounce> {
  static constexpr MessageType value = MessageType::session_announce;
};
template <>
struct MessageTypeOf<MonitorReport> {
  static constexpr MessageType value = MessageType::monitor_report;
};
template <>
struct MessageTypeOf<ClockSync> {
  static constexpr MessageType value = MessageType::clock_sync;
};
template <>
struct MessageTypeOf<OperatorCommand> {
  static constexpr MessageType value = MessageType::operator_command;
};

struct EndpointShared;

// A participant's event queue; shared by its endpoints.
class EventSink {
 public:
  explicit EventSink(std::function<void(const Event&)> cb) : on_event_(std::move(cb)) {}
  // Counts, queues and forwards one event. Called on vendor threads.
  void raise(EndpointShared& ep, EventKind kind, std::int32_t current, std::int32_t change,
             const char* policy = nullptr) noexcept;
  [[nodiscard]] bool poll(Event& out) noexcept { return queue_.try_pop(out); }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  MpmcQueue<Event, 256> queue_;
  std::atomic<std::uint64_t> dropped_{0};
  std::function<void(const Event&)> on_event_;
};

// State one endpoint shares with its vendor callbacks. Address-stable (heap) for its lifetime.
struct EndpointShared {
  std::string topic;
  EndpointCounters counters;
  EventSink* events{nullptr};
};

// Receives converted samples from a backend reader (vendor thread).
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void on_sample(const void* plain, std::uint64_t writer_id) noexcept = 0;
};

class BackendWriter {
 public:
  virtual ~BackendWriter() = default;
  // `plain` points to the plain struct of the writer's MessageType. One writing thread per writer.
  [[nodiscard]] virtual bool write(const void* plain) noexcept = 0;
};

class BackendReader {
 public:
  virtual ~BackendReader() = default;
};

class BackendParticipant {
 public:
  virtual ~BackendParticipant() = default;
  [[nodiscard]] virtual std::unique_ptr<BackendWriter> create_writer(MessageType type, const std::string& topic,
                                                                     const TopicQos& qos, EndpointShared& ep) = 0;
  [[nodiscard]] virtual std::unique_ptr<BackendReader> create_reader(MessageType type, const std::string& topic,
                                                                     const TopicQos& qos, EndpointShared& ep,
                                                                     SampleSink& sink) = 0;
  // The registered DDS type name of a MessageType (identical across vendors; a test checks it).
  [[nodiscard]] virtual std::string type_name(MessageType type) const = 0;
};

std::unique_ptr<BackendParticipant> make_fastdds_participant(const ParticipantOptions& o);
std::unique_ptr<BackendParticipant> make_cyclonedds_participant(const ParticipantOptions& o);

// What endpoints keep alive: the vendor participant and the event queue.
struct ParticipantCore {
  EventSink events;
  std::unique_ptr<BackendParticipant> backend;
  Vendor vendor{Vendor::fastdds};
  explicit ParticipantCore(std::function<void(const Event&)> cb) : events(std::move(cb)) {}
};

// Vendors report policies by id; both map them to these names.
[[nodiscard]] const char* policy_name(Vendor vendor, std::uint32_t dds_policy_id) noexcept;

}  // namespace detail
}  // namespace teleop::transport
