// Session compatibility: what a node announces (SessionAnnounce) and the check that the
// peer's announcement describes the same session (protocol, dimension, rate, gains,
// delay bounds, robot pair). A mismatch is refused with a message naming the field.
#pragma once

#include <optional>
#include <string>

#include "teleop/sim/scenario.hpp"
#include "teleop/transport/messages.hpp"

namespace teleop::node {

// The robot pair both nodes must agree on, e.g. "elbow3_sim/spatial2_sim".
[[nodiscard]] std::string model_pair(const sim::Scenario& sc);

// Our announcement: gains (4.3), (4.7), Tbar from the scenario's delays, the robot pair.
[[nodiscard]] transport::SessionAnnounce make_announce(const sim::Scenario& sc, transport::Role role,
                                                       std::uint32_t session_id, int task_dim);

struct Mismatch {
  std::string field;  // e.g. "lambda"
  std::string ours;
  std::string theirs;
  [[nodiscard]] std::string message() const;  // "lambda: ours 1.4, peer 1.2"
};

// nullopt when `peer` (from the other role) is compatible with `own`. Doubles are compared
// with a relative tolerance of 1e-9 (both sides parse the same decimal text).
// session_id 0 on either side means "any".
[[nodiscard]] std::optional<Mismatch> check_compatible(const transport::SessionAnnounce& own,
                                                       const transport::SessionAnnounce& peer);

}  // namespace teleop::node
