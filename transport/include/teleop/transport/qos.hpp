// One QoS profile: every policy of every topic class set explicitly, parsed from YAML
// (deploy/qos/default.yaml). The per-topic section parser takes a YAML node so other
// profiles (e.g. the delay emulator's) can embed the same format.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace YAML {
class Node;
}

namespace teleop::transport {

enum class Reliability : std::uint8_t { best_effort, reliable };
enum class Durability : std::uint8_t { volatile_, transient_local };
enum class HistoryKind : std::uint8_t { keep_last, keep_all };
enum class LivelinessKind : std::uint8_t { automatic, manual_by_participant, manual_by_topic };

inline constexpr std::int64_t kInfinite = 0;  // deadline_ns / lease_ns value meaning "infinite"

struct TopicQos {
  Reliability reliability{Reliability::best_effort};
  Durability durability{Durability::volatile_};
  HistoryKind history{HistoryKind::keep_last};
  std::int32_t depth{1};                // KEEP_LAST depth (also the resource limit for KEEP_ALL)
  std::int64_t deadline_ns{kInfinite};  // expected max gap between samples
  LivelinessKind liveliness{LivelinessKind::automatic};
  std::int64_t lease_ns{kInfinite};  // liveliness lease duration
  bool operator==(const TopicQos&) const = default;
};

// Topic classes of the profile (see docs/transport.md for the topic table).
inline constexpr const char* kQosState = "state";
inline constexpr const char* kQosAnnounce = "announce";
inline constexpr const char* kQosMonitor = "monitor";
inline constexpr const char* kQosClockSync = "clock_sync";
inline constexpr const char* kQosPing = "ping";
inline constexpr const char* kQosCommand = "command";  // a person's command (dashboard -> leader)

struct QosProfile {
  std::map<std::string, TopicQos> topics;  // topic class -> QoS
  // Throws QosConfigError naming the class when it is missing.
  [[nodiscard]] const TopicQos& at(const std::string& topic_class) const;
  // For a class added after profile files were written (command): the file's own section when
  // it has one, else the built-in profile's, so older profiles keep working.
  [[nodiscard]] TopicQos at_or_builtin(const std::string& topic_class) const;
  bool operator==(const QosProfile&) const = default;
};

// A malformed profile: the message names the file, the field and the reason.
class QosConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses one per-topic section, e.g. {reliability: reliable, durability: volatile,
// history: keep_last, depth: 4, deadline_ms: 20, liveliness: automatic, lease_ms: 1000}.
// Every field is required (no silent vendor defaults); unknown fields are errors.
// `where` prefixes error messages, e.g. "deploy/qos/default.yaml: qos.state".
[[nodiscard]] TopicQos parse_topic_qos(const YAML::Node& node, const std::string& where);

// Parses a map of topic class -> section (the value of the `qos:` key).
[[nodiscard]] QosProfile parse_qos_profile(const YAML::Node& node, const std::string& where);

// Loads `path` and parses its top-level `qos:` map. Throws QosConfigError.
[[nodiscard]] QosProfile load_qos_profile(const std::string& path);

// The built-in profile; identical to deploy/qos/default.yaml (a test pins that).
[[nodiscard]] QosProfile default_qos_profile();

[[nodiscard]] const char* to_string(Reliability r) noexcept;
[[nodiscard]] const char* to_string(Durability d) noexcept;
[[nodiscard]] const char* to_string(HistoryKind h) noexcept;
[[nodiscard]] const char* to_string(LivelinessKind l) noexcept;

}  // namespace teleop::transport
