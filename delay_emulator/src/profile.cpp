#include "teleop/delay_emulator/profile.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

namespace teleop::delay_emulator {

EmulatorProfile load_profile(const std::string& file, std::optional<std::uint64_t> seed_override) {
  auto fail = [&](const std::string& field, const std::string& why) -> ProfileError {
    return ProfileError(file + ": " + field + ": " + why);
  };
  YAML::Node root;
  std::error_code ec;  // a directory: see delay::yaml::refuse_directory (yaml-cpp leaks, libstdc++ throws)
  if (std::filesystem::is_directory(file, ec)) throw ProfileError(file + ": is a directory, not a file");
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw ProfileError(file + ": " + e.what());
  }
  if (!root.IsMap()) throw fail("(top)", "expected a map with keys name, seed, topics");
  // Keys must be plain names (YAML allows lists and maps as keys; as<std::string> would throw).
  auto key_of = [&](const YAML::Node& key, const std::string& where) -> std::string {
    if (!key.IsScalar()) throw fail(where, "expected plain names as keys");
    return key.Scalar();
  };
  for (const auto& kv : root) {
    const auto k = key_of(kv.first, "(top)");
    if (k != "name" && k != "seed" && k != "topics" && k != "description")
      throw fail(k, "unknown field (allowed: name, description, seed, topics)");
  }
  EmulatorProfile p;
  p.file = file;
  if (root["name"] && !root["name"].IsScalar()) throw fail("name", "expected a string");
  p.name = root["name"] ? root["name"].as<std::string>() : file;
  try {
    if (root["seed"]) p.seed = root["seed"].as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    throw fail("seed", "expected a non-negative integer");
  }
  if (seed_override) p.seed = *seed_override;
  const YAML::Node topics = root["topics"];
  if (!topics || !topics.IsMap() || topics.size() == 0)
    throw fail("topics", "missing or empty (a map: state, announce, monitor, clock)");
  std::uint64_t index = 0;
  for (const auto& kv : topics) {
    const auto cls = key_of(kv.first, "topics");
    const std::string where = "topics." + cls;
    bool known = false;
    for (const char* c : kRelayedClasses) known = known || cls == c;
    if (!known) throw fail(where, "unknown topic class (relayed: state, announce, monitor, clock)");
    const YAML::Node t = kv.second;
    if (!t.IsMap()) throw fail(where, "expected a map with qos, leader_to_follower, follower_to_leader");
    for (const auto& f : t) {
      const auto k = key_of(f.first, where);
      if (k != "qos" && k != "leader_to_follower" && k != "follower_to_leader")
        throw fail(where + "." + k, "unknown field (allowed: qos, leader_to_follower, follower_to_leader)");
    }
    if (!t["qos"]) throw fail(where + ".qos", "missing (every QoS policy is set explicitly)");
    TopicLink link;
    try {
      link.qos = transport::parse_topic_qos(t["qos"], file + ": " + where + ".qos");
    } catch (const transport::QosConfigError& e) {
      throw ProfileError(e.what());
    }
    try {
      const std::uint64_t s = p.seed + 2 * index;
      if (t["leader_to_follower"])
        link.links.leader_to_follower =
            delay::parse_link_profile(t["leader_to_follower"], file, where + ".leader_to_follower", s);
      else
        link.links.leader_to_follower.seed = s;
      if (t["follower_to_leader"])
        link.links.follower_to_leader =
            delay::parse_link_profile(t["follower_to_leader"], file, where + ".follower_to_leader", s + 1);
      else
        link.links.follower_to_leader.seed = s + 1;
    } catch (const ProfileError&) {
      throw;
    } catch (const std::exception& e) {
      throw ProfileError(e.what());
    }
    // A seed given in the file wins; a command-line --seed shifts every direction.
    if (seed_override) {
      link.links.leader_to_follower.seed = *seed_override + 2 * index;
      link.links.follower_to_leader.seed = *seed_override + 2 * index + 1;
    }
    p.topics[cls] = link;
    ++index;
  }
  return p;
}

}  // namespace teleop::delay_emulator
