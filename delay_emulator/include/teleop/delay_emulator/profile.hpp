// The delay emulator's profile: one YAML file that says how the link behaves, per topic
// class (state, announce, monitor) and per direction: the delay model (core/delay link
// profile: constant, jitter, trace, loss, duplication, reordering, bandwidth) and the DDS
// QoS of the topic (transport's QoS section format). See docs/nodes.md.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "teleop/delay/profile_yaml.hpp"
#include "teleop/transport/qos.hpp"

namespace teleop::delay_emulator {

class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TopicLink {
  transport::TopicQos qos;
  delay::LinkProfiles links;  // leader_to_follower (T_r), follower_to_leader (T_s)
};

struct EmulatorProfile {
  std::string file;
  std::string name;
  std::uint64_t seed = 1;
  std::map<std::string, TopicLink> topics;  // topic class -> link
};

// Known topic classes; others are errors (clock_sync is not relayed: NTP-style probes
// through an asymmetric emulated link would measure the asymmetry as clock offset).
// "clock": ClockSync requests leader -> follower and replies follower -> leader (teleop_clock);
// give it no delay section (an ideal link) unless the test is the estimator's own residual.
inline constexpr const char* kRelayedClasses[] = {"state", "announce", "monitor", "clock"};

// Loads and checks `file`. seed_override replaces the file's seed. Each direction gets
// seed + 2 * index (+1 for follower_to_leader) unless it sets its own. Throws ProfileError
// "<file>: <field>: <reason>".
[[nodiscard]] EmulatorProfile load_profile(const std::string& file, std::optional<std::uint64_t> seed_override = {});

}  // namespace teleop::delay_emulator
