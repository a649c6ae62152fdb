// The two ends of the teleoperator as the nodes and the simulator use them: each steps
// one control tick from its own measured (q, qdot) and the latest delayed state message
// of the other side, and produces a torque command plus the state message it sends.
// Transport (DDS or an in-process delay line) and the plant stay outside.
#pragma once

#include <cstdint>

#include "teleop/control/task_space_law.hpp"

namespace teleop::control {

// What travels between the sides every tick (SEED_NOTES 3: X and Xdot both).
struct StateMsg {
  double stamp_s = 0.0;  // sender's time when X was measured
  std::uint64_t seq = 0;
  model::VecX X;
  model::VecX Xdot;
};

class Side {
 public:
  Side(const model::Model& controller_model, LawParams params, SubtaskParams subtasks = {})
      : law_(controller_model, std::move(params), std::move(subtasks)) {
    remote_.X = model::VecX::Zero(controller_model.task_dim());
    remote_.Xdot = model::VecX::Zero(controller_model.task_dim());
    remote_.Xddot = model::VecX::Zero(controller_model.task_dim());
  }

  // One tick at time t_s: remote is the delayed message of the other side (the caller's
  // delay line / playout buffer decides which one). Returns the torque command.
  const LawOutput& step(double t_s, const model::VecQ& q, const model::VecQ& qdot, const StateMsg& remote,
                        double dt) noexcept {
    remote_.X = remote.X;
    remote_.Xdot = remote.Xdot;
    const LawOutput& o = law_.step(q, qdot, remote_, dt);
    out_msg_.stamp_s = t_s;
    ++out_msg_.seq;
    out_msg_.X = o.X;
    out_msg_.Xdot = o.Xdot;
    return o;
  }

  // Own state message of the last tick (to be sent to the other side).
  [[nodiscard]] const StateMsg& outgoing() const noexcept { return out_msg_; }
  [[nodiscard]] const TaskSpaceLaw& law() const noexcept { return law_; }
  [[nodiscard]] TaskSpaceLaw& law() noexcept { return law_; }

 private:
  TaskSpaceLaw law_;
  RemoteState remote_;
  StateMsg out_msg_;
};

// The rigid leader: square J_r (J^+ = J^-1 away from singularities), no null space.
class LeaderSide : public Side {
 public:
  LeaderSide(const model::Model& m, LawParams params) : Side(m, std::move(params)) {}
};

// The redundant soft follower, with its null-space sub-tasks.
class FollowerSide : public Side {
 public:
  FollowerSide(const model::Model& m, LawParams params, SubtaskParams subtasks)
      : Side(m, std::move(params), std::move(subtasks)) {}
};

}  // namespace teleop::control
