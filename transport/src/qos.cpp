// QoS profile parsing (see qos.hpp). Errors name the file, the field and the reason.
#include "teleop/transport/qos.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <set>

namespace teleop::transport {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& field, const std::string& reason) {
  throw QosConfigError(where + "." + field + ": " + reason);
}

std::string scalar(const YAML::Node& node, const std::string& where, const std::string& field) {
  const YAML::Node v = node[field];
  if (!v) fail(where, field, "missing (every QoS policy must be set explicitly)");
  if (!v.IsScalar()) fail(where, field, "expected a scalar");
  return v.Scalar();
}

template <class E>
E choose(const YAML::Node& node, const std::string& where, const std::string& field,
         std::initializer_list<std::pair<const char*, E>> options) {
  const std::string v = scalar(node, where, field);
  std::string names;
  for (const auto& [name, value] : options) {
    if (v == name) return value;
    names += names.empty() ? name : std::string("|") + name;
  }
  fail(where, field, "expected " + names + ", got '" + v + "'");
}

// Milliseconds (non-negative number) or "infinite"; returns ns, kInfinite for infinite.
std::int64_t duration_ms(const YAML::Node& node, const std::string& where, const std::string& field) {
  const std::string v = scalar(node, where, field);
  if (v == "infinite") return kInfinite;
  double ms = 0.0;
  try {
    ms = node[field].as<double>();
  } catch (const YAML::Exception&) {
    fail(where, field, "expected milliseconds or 'infinite', got '" + v + "'");
  }
  if (!std::isfinite(ms) || ms <= 0.0)
    fail(where, field, "expected a positive number of milliseconds or 'infinite', got '" + v + "'");
  // In ns the value must fit an int64 and must not round to 0, which means infinite.
  if (ms > 9e12 || ms < 1e-6) fail(where, field, "expected 1e-6 .. 9e12 milliseconds or 'infinite', got '" + v + "'");
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}

}  // namespace

const TopicQos& QosProfile::at(const std::string& topic_class) const {
  auto it = topics.find(topic_class);
  if (it == topics.end()) throw QosConfigError("QoS profile has no topic class '" + topic_class + "'");
  return it->second;
}

TopicQos QosProfile::at_or_builtin(const std::string& topic_class) const {
  auto it = topics.find(topic_class);
  return it != topics.end() ? it->second : default_qos_profile().at(topic_class);
}

TopicQos parse_topic_qos(const YAML::Node& node, const std::string& where) {
  if (!node.IsMap()) throw QosConfigError(where + ": expected a map of QoS policies");
  static const std::set<std::string> kKnown = {"reliability", "durability", "history", "depth",
                                               "deadline_ms", "liveliness", "lease_ms"};
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw QosConfigError(where + ": expected plain policy names as keys");
    const auto key = kv.first.as<std::string>();
    if (!kKnown.count(key))
      fail(where, key,
           "unknown field (known: reliability, durability, history, depth, deadline_ms, liveliness, lease_ms)");
  }
  TopicQos q;
  q.reliability = choose<Reliability>(node, where, "reliability",
                                      {{"best_effort", Reliability::best_effort}, {"reliable", Reliability::reliable}});
  q.durability =
      choose<Durability>(node, where, "durability",
                         {{"volatile", Durability::volatile_}, {"transient_local", Durability::transient_local}});
  q.history = choose<HistoryKind>(node, where, "history",
                                  {{"keep_last", HistoryKind::keep_last}, {"keep_all", HistoryKind::keep_all}});
  const std::string depth = scalar(node, where, "depth");
  try {
    q.depth = node["depth"].as<std::int32_t>();
  } catch (const YAML::Exception&) {
    fail(where, "depth", "expected an integer, got '" + depth + "'");
  }
  if (q.depth < 1 || q.depth > 100000) fail(where, "depth", "expected 1..100000, got " + depth);
  q.deadline_ns = duration_ms(node, where, "deadline_ms");
  q.liveliness = choose<LivelinessKind>(node, where, "liveliness",
                                        {{"automatic", LivelinessKind::automatic},
                                         {"manual_by_participant", LivelinessKind::manual_by_participant},
                                         {"manual_by_topic", LivelinessKind::manual_by_topic}});
  q.lease_ns = duration_ms(node, where, "lease_ms");
  return q;
}

QosProfile parse_qos_profile(const YAML::Node& node, const std::string& where) {
  if (!node || !node.IsMap()) throw QosConfigError(where + ": expected a map of topic class -> QoS policies");
  QosProfile p;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw QosConfigError(where + ": expected plain topic class names as keys");
    const auto name = kv.first.as<std::string>();
    p.topics[name] = parse_topic_qos(kv.second, where + "." + name);
  }
  return p;
}

QosProfile load_qos_profile(const std::string& path) {
  YAML::Node root;
  std::error_code ec;  // a directory: see delay::yaml::refuse_directory (yaml-cpp leaks, libstdc++ throws)
  if (std::filesystem::is_directory(path, ec)) throw QosConfigError(path + ": is a directory, not a file");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw QosConfigError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw QosConfigError(path + ": YAML syntax error: " + e.what());
  }
  if (!root.IsMap() || !root["qos"]) throw QosConfigError(path + ": qos: missing top-level key");
  return parse_qos_profile(root["qos"], path + ": qos");
}

QosProfile default_qos_profile() {
  constexpr std::int64_t ms = 1'000'000;
  QosProfile p;
  p.topics[kQosState] = {Reliability::best_effort,
                         Durability::volatile_,
                         HistoryKind::keep_last,
                         4,
                         50 * ms,
                         LivelinessKind::automatic,
                         1000 * ms};
  p.topics[kQosAnnounce] = {Reliability::reliable,
                            Durability::transient_local,
                            HistoryKind::keep_last,
                            1,
                            kInfinite,
                            LivelinessKind::automatic,
                            2000 * ms};
  p.topics[kQosMonitor] = {Reliability::reliable,
                           Durability::volatile_,
                           HistoryKind::keep_last,
                           16,
                           kInfinite,
                           LivelinessKind::automatic,
                           2000 * ms};
  p.topics[kQosClockSync] = {Reliability::best_effort,
                             Durability::volatile_,
                             HistoryKind::keep_last,
                             8,
                             kInfinite,
                             LivelinessKind::automatic,
                             2000 * ms};
  p.topics[kQosPing] = {Reliability::best_effort,
                        Durability::volatile_,
                        HistoryKind::keep_last,
                        16,
                        kInfinite,
                        LivelinessKind::automatic,
                        kInfinite};
  p.topics[kQosCommand] = {Reliability::reliable,
                           Durability::volatile_,
                           HistoryKind::keep_last,
                           4,
                           kInfinite,
                           LivelinessKind::automatic,
                           2000 * ms};
  return p;
}

const char* to_string(Reliability r) noexcept { return r == Reliability::reliable ? "reliable" : "best_effort"; }
const char* to_string(Durability d) noexcept {
  return d == Durability::transient_local ? "transient_local" : "volatile";
}
const char* to_string(HistoryKind h) noexcept { return h == HistoryKind::keep_all ? "keep_all" : "keep_last"; }
const char* to_string(LivelinessKind l) noexcept {
  switch (l) {
    case LivelinessKind::manual_by_participant:
      return "manual_by_participant";
    case LivelinessKind::manual_by_topic:
      return "manual_by_topic";
    default:
      return "automatic";
  }
}

}  // namespace teleop::transport
