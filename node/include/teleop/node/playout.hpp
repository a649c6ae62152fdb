// The node's optional playout stage (--playout): inbound peer states pass through core/delay's
// PlayoutBuffer at the constant Tbar of that direction, so the law sees the peer delayed by
// exactly Tbar_i (the constant delay the RTSBT proof assumes) instead of by whatever the network
// did. Stamps are on the sender's CLOCK_REALTIME; the clock offset is 0 (hosts synchronised, as
// the session epoch already assumes; no ClockSync exchange yet). No allocation after construction.
#pragma once

#include <cstdint>

#include "teleop/delay/playout_buffer.hpp"
#include "teleop/delay/stats.hpp"
#include "teleop/model/types.hpp"
#include "teleop/transport/messages.hpp"

namespace teleop::node {

struct PeerState {
  model::VecX X, Xdot;
};

struct PeerStateLerp {
  void operator()(const PeerState& a, const PeerState& b, double alpha, PeerState& out) const noexcept {
    out.X = a.X + alpha * (b.X - a.X);
    out.Xdot = a.Xdot + alpha * (b.Xdot - a.Xdot);
  }
};

class InboundPlayout {
 public:
  // tbar_s: the constant delay to produce; max_age_s: the oldest sample the stream accepts (sizes the buffer).
  InboundPlayout(double tbar_s, double period_s, double max_age_s, int task_dim);

  void push(const transport::TaskSpaceState& m, std::int64_t arrival_ns) noexcept;
  // The peer state due at now_ns into X, Xdot; false (unchanged) while nothing is due yet.
  bool output(std::int64_t now_ns, model::VecX& X, model::VecX& Xdot) noexcept;

  [[nodiscard]] const delay::PlayoutCounters& counters() const noexcept { return buf_.counters(); }
  // now - stamp of the sample the law used (fresh outputs): Tbar .. Tbar + one period when on time.
  [[nodiscard]] const delay::Histogram& effective_delay() const noexcept { return eff_; }
  [[nodiscard]] double tbar_s() const noexcept { return tbar_s_; }

 private:
  double tbar_s_;
  int n_;
  delay::PlayoutBuffer<PeerState, PeerStateLerp> buf_;
  PeerState in_, out_;
  delay::Histogram eff_;
};

}  // namespace teleop::node
