// YAML loader for link profiles, shared by the delay emulator and scenario files.
// A malformed profile stops start-up with "<file>: <field>: <reason>". Times accept
// either a `_s` or a `_ms` suffix (not both). See docs/delay.md for the format.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "teleop/delay/link_profile.hpp"
#include "teleop/delay/playout_buffer.hpp"

namespace teleop::delay {

// Both directions of a link. Names follow the dissertation: T_r is leader -> follower,
// T_s is follower -> leader.
struct LinkProfiles {
  LinkProfile leader_to_follower;  // T_r
  LinkProfile follower_to_leader;  // T_s
};

// One direction from a YAML map. `file` and `field` (dotted path of `node`) are used in
// error messages; a trace path is resolved relative to the directory of `file`.
[[nodiscard]] LinkProfile parse_link_profile(const YAML::Node& node, const std::string& file, const std::string& field,
                                             std::uint64_t default_seed = 1);

// A section with keys `leader_to_follower` and `follower_to_leader` (either may be
// absent: an ideal link). Default seeds 1 and 2 so the directions are independent.
[[nodiscard]] LinkProfiles parse_link_profiles(const YAML::Node& section, const std::string& file,
                                               const std::string& field);

// Playout-buffer settings (docs/delay.md): delay_s/_ms (optional: Tbar_i is usually set by the
// caller from the scenario's bound), period, bridge (hold | extrapolate), max_extrapolation,
// gap_factor, interpolate, discard_late, delay_slew, capacity. Absent node: defaults.
[[nodiscard]] PlayoutConfig parse_playout_config(const YAML::Node& node, const std::string& file,
                                                 const std::string& field);

// Loads `file` and parses the section at dotted path `section` (e.g. "link").
[[nodiscard]] LinkProfiles load_link_profiles(const std::string& file, const std::string& section);

}  // namespace teleop::delay
