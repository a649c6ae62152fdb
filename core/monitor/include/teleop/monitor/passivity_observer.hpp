// Time-domain passivity observer/controller for one port of the communication channel
// (Ryu-Hannaford PO/PC in the distributed energy-flow form of Artigas et al.): each side
// splits its port power into energy entering the channel (E_in) and leaving it (E_out),
// sends E_in to the peer, and checks that what leaves here never exceeds what entered
// at the peer port one delay earlier: W(t) = E_in_peer(t - T) - E_out(t) >= 0. When W
// would go negative, a variable damper alpha dissipates exactly the deficit this step.
// Port convention: f is the force the channel applies to this robot (e.g. -taubar_i of
// (4.7) in task space), v the robot velocity; p = f^T v > 0 means energy out of the channel.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::monitor {

struct PassivityConfig {
  double alpha_max = 200.0;  // largest damping the controller may add, N s/m
  double v_eps = 1e-6;       // below this speed no damping can dissipate anything
  bool control = true;       // false: observer only
};

struct PassivityResult {
  double alpha = 0.0;   // damping applied this step (f_modified = f - alpha v)
  double w = 0.0;       // observed energy margin after control
  double power = 0.0;   // port power after control
  bool active = false;  // the controller acted
};

class PassivityPort {
 public:
  explicit PassivityPort(const PassivityConfig& cfg = {}) : cfg_(cfg) {}

  // e_in_peer_delayed: the peer's E_in as last received (it carries its own delay).
  // Writes the force to apply into f_out (may alias nothing; sized like f).
  PassivityResult step(double dt, const model::VecX& f, const model::VecX& v, double e_in_peer_delayed,
                       model::VecX& f_out) noexcept {
    PassivityResult r;
    f_out = f;
    const double p = f.dot(v);
    const double v2 = v.squaredNorm();
    double e_out_next = e_out_ + std::max(p, 0.0) * dt;
    r.w = e_in_peer_delayed - e_out_next;
    min_w_ = std::min(min_w_, r.w);
    double p_applied = p;
    if (cfg_.control && r.w < 0.0 && v2 > cfg_.v_eps * cfg_.v_eps && dt > 0.0) {
      r.alpha = std::min(cfg_.alpha_max, -r.w / (dt * v2));
      f_out = f - r.alpha * v;
      p_applied = p - r.alpha * v2;
      dissipated_ += r.alpha * v2 * dt;
      r.active = true;
      ++active_steps_;
      e_out_next = e_out_ + std::max(p_applied, 0.0) * dt;
      r.w = e_in_peer_delayed - e_out_next;
    }
    e_out_ = e_out_next;
    e_in_ += std::max(-p, 0.0) * dt;
    r.power = p_applied;
    return r;
  }

  [[nodiscard]] double e_in() const noexcept { return e_in_; }  // send this to the peer
  [[nodiscard]] double e_out() const noexcept { return e_out_; }
  [[nodiscard]] double dissipated() const noexcept { return dissipated_; }  // "active energy" the PC removed
  [[nodiscard]] double min_observed() const noexcept { return min_w_; }     // most negative W before control
  [[nodiscard]] std::uint64_t active_steps() const noexcept { return active_steps_; }

 private:
  PassivityConfig cfg_;
  double e_in_ = 0.0, e_out_ = 0.0, dissipated_ = 0.0;
  double min_w_ = INFINITY;
  std::uint64_t active_steps_ = 0;
};

}  // namespace teleop::monitor
