#include "teleop/node/compat.hpp"

#include <cmath>
#include <sstream>

namespace teleop::node {

std::string model_pair(const sim::Scenario& sc) {
  const std::string l = sc.leader ? sc.leader->model.preset : std::string("none");
  return l + "/" + sc.follower.model.preset;
}

transport::SessionAnnounce make_announce(const sim::Scenario& sc, transport::Role role, std::uint32_t session_id,
                                         int task_dim) {
  transport::SessionAnnounce a;
  a.protocol_version = transport::kProtocolVersion;
  a.role = role;
  a.session_id = session_id;
  a.dim = static_cast<std::uint8_t>(task_dim);
  a.control_rate_hz = sc.control_rate_hz;
  a.lambda = sc.gains.lambda;
  a.k_r = sc.gains.k_r;
  a.k_J = sc.gains.k_J;
  a.Tbar_r = sc.delay_leader_to_follower_s;
  a.Tbar_s = sc.delay_follower_to_leader_s;
  transport::set_model_name(a, model_pair(sc).c_str());
  return a;
}

std::string Mismatch::message() const { return field + ": ours " + ours + ", peer " + theirs; }

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}
bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }
}  // namespace

std::optional<Mismatch> check_compatible(const transport::SessionAnnounce& own,
                                         const transport::SessionAnnounce& peer) {
  if (own.protocol_version != peer.protocol_version)
    return Mismatch{"protocol_version", std::to_string(own.protocol_version), std::to_string(peer.protocol_version)};
  if (peer.role == own.role || peer.role == transport::Role::unknown)
    return Mismatch{"role", "peer must be the other role", transport::role_name(peer.role)};
  if (own.session_id != 0 && peer.session_id != 0 && own.session_id != peer.session_id)
    return Mismatch{"session_id", std::to_string(own.session_id), std::to_string(peer.session_id)};
  if (own.dim != peer.dim) return Mismatch{"dim", std::to_string(own.dim), std::to_string(peer.dim)};
  const struct {
    const char* name;
    double a, b;
  } fields[] = {{"control_rate_hz", own.control_rate_hz, peer.control_rate_hz},
                {"lambda", own.lambda, peer.lambda},
                {"k_r", own.k_r, peer.k_r},
                {"k_J", own.k_J, peer.k_J},
                {"Tbar_r", own.Tbar_r, peer.Tbar_r},
                {"Tbar_s", own.Tbar_s, peer.Tbar_s}};
  for (const auto& f : fields)
    if (!same(f.a, f.b)) return Mismatch{f.name, num(f.a), num(f.b)};
  const std::string mo(own.model_name.data()), mp(peer.model_name.data());
  if (mo != mp) return Mismatch{"model", mo, mp};
  return std::nullopt;
}

}  // namespace teleop::node
