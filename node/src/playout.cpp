// InboundPlayout: core/delay's PlayoutBuffer for the peer's state stream (see playout.hpp).
#include "teleop/node/playout.hpp"

#include <cmath>

namespace teleop::node {

namespace {
delay::PlayoutConfig config(double tbar_s, double period_s, double max_age_s) {
  delay::PlayoutConfig c;
  c.delay_s = tbar_s;
  c.period_s = period_s;
  c.bridge = delay::BridgeMode::kHold;  // a gap holds the last state (no extrapolated motion)
  c.capacity = static_cast<std::size_t>(std::ceil((max_age_s + 0.5) / period_s)) + 64;
  return c;
}
}  // namespace

InboundPlayout::InboundPlayout(double tbar_s, double period_s, double max_age_s, int task_dim)
    : tbar_s_(tbar_s), n_(task_dim), buf_(config(tbar_s, period_s, max_age_s)), eff_(10e-6, 200000) {
  in_.X = in_.Xdot = out_.X = out_.Xdot = model::VecX::Zero(task_dim);
}

void InboundPlayout::push(const transport::TaskSpaceState& m, std::int64_t arrival_ns) noexcept {
  for (int i = 0; i < n_; ++i) {
    in_.X[i] = m.x[static_cast<std::size_t>(i)];
    in_.Xdot[i] = m.xdot[static_cast<std::size_t>(i)];
  }
  (void)buf_.push(m.stamp_ns, arrival_ns, in_);
}

bool InboundPlayout::output(std::int64_t now_ns, model::VecX& X, model::VecX& Xdot) noexcept {
  const delay::PlayoutOutput o = buf_.output(now_ns, out_);
  if (o.status == delay::PlayoutStatus::kEmpty) return false;
  if (o.status == delay::PlayoutStatus::kFresh) eff_.add(o.effective_delay_s);
  X = out_.X;
  Xdot = out_.Xdot;
  return true;
}

}  // namespace teleop::node
