#include "teleop/sim/delay_line.hpp"

#include <cmath>

namespace teleop::sim {

DelayLine::DelayLine(std::unique_ptr<DelayModel> model, double period_s, control::StateMsg initial)
    : model_(std::move(model)), latest_(std::move(initial)) {
  const auto cap = static_cast<std::size_t>(std::ceil(model_->max_delay_s() / period_s)) + 4;
  ring_.assign(cap, Entry{0.0, latest_});
}

void DelayLine::send(const control::StateMsg& msg) noexcept {
  const double arrive = msg.stamp_s + model_->delay_s(msg.stamp_s, msg.seq);
  if (count_ == ring_.size()) {  // full: the oldest in-flight message is dropped
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
  Entry& e = ring_[(head_ + count_) % ring_.size()];
  e.arrive_s = arrive;
  e.msg = msg;
  ++count_;
}

const control::StateMsg& DelayLine::receive(double t_s) noexcept {
  // Tolerance: a message due exactly at t (constant delay, multiples of the tick) counts as arrived.
  const double t = t_s + 1e-9;
  while (count_ > 0 && ring_[head_].arrive_s <= t) {
    const Entry& e = ring_[head_];
    if (e.msg.stamp_s >= latest_.stamp_s) latest_ = e.msg;
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
  return latest_;
}

}  // namespace teleop::sim
