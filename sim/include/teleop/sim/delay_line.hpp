// In-process stand-in for the network: one DelayLine per direction carries StateMsg
// from sender to receiver after a delay given by a DelayModel. Constant delay now
// (4.3: T_r, T_s constant); a jittered or trace-driven model plugs in through the same
// interface. Delivery is in send order (like the TCP link of the 4.6 rig): with jitter a
// message waits behind an earlier, later-arriving one.
#pragma once

#include <memory>
#include <vector>

#include "teleop/control/sides.hpp"

namespace teleop::sim {

class DelayModel {
 public:
  virtual ~DelayModel() = default;
  // Delay of the message sent at send_t_s (may vary per message).
  [[nodiscard]] virtual double delay_s(double send_t_s, std::uint64_t seq) noexcept = 0;
  // Upper bound (sizes the buffer; T_bar_i of the proofs).
  [[nodiscard]] virtual double max_delay_s() const noexcept = 0;
};

class ConstantDelay final : public DelayModel {
 public:
  explicit ConstantDelay(double delay_s) : d_(delay_s) {}
  double delay_s(double, std::uint64_t) noexcept override { return d_; }
  double max_delay_s() const noexcept override { return d_; }

 private:
  double d_;
};

class DelayLine {
 public:
  // period_s: the sender's tick (sizes the ring). initial: what the receiver sees before
  // the first message arrives (the sender's initial state held, as in X(t - T) for t < T).
  DelayLine(std::unique_ptr<DelayModel> model, double period_s, control::StateMsg initial);

  void send(const control::StateMsg& msg) noexcept;
  // Newest message delivered by t (held until the next). No allocation.
  [[nodiscard]] const control::StateMsg& receive(double t_s) noexcept;

 private:
  struct Entry {
    double arrive_s;
    control::StateMsg msg;
  };
  std::unique_ptr<DelayModel> model_;
  std::vector<Entry> ring_;
  std::size_t head_ = 0, count_ = 0;
  control::StateMsg latest_;
};

}  // namespace teleop::sim
