#include "teleop/node/robot_port.hpp"

#include <stdexcept>

#include "teleop/sim/environment.hpp"
#include "teleop/sim/operator.hpp"
#include "teleop/sim/simulated_arm.hpp"

namespace teleop::node {

using model::VecQ;
using model::VecX;

namespace {

// A side's simulated arm (sim::SimulatedArm: teleop_sim's own plant, actuator, FEM mapping and
// sensor fault) at the scenario's plant rate, with the tip force of its side: the operator's
// (leader) or the walls' and the disturbance (follower), evaluated on the true tip as teleop_sim does.
class SimulatedRobot final : public RobotPort {
 public:
  enum class Kind { leader, follower };
  SimulatedRobot(Kind kind, sim::SimulatedArm arm, std::unique_ptr<sim::TipForce> tip, const sim::Scenario& sc,
                 input::DeviceOperator* device = nullptr)
      : kind_(kind), arm_(std::move(arm)), tip_(std::move(tip)), walls_(sc.walls), device_(device) {
    sub_ = std::max(1, static_cast<int>(std::lround(sc.plant_rate_hz / sc.control_rate_hz)));
    force_ = VecX::Zero(arm_.plant->model().task_dim());
    X_ = Xdot_ = force_;
    measure(0.0);
  }
  int dof() const noexcept override { return arm_.controller_model->dof(); }
  int task_dim() const noexcept override { return arm_.controller_model->task_dim(); }
  void measure(double t_s) noexcept override {
    arm_.measure(t_s);
    arm_.tip(X_, Xdot_);
    const sim::Plant& p = *arm_.plant;
    if (kind_ == Kind::leader) {
      force_ = tip_->force(t_s, p.X(), p.Xdot());
    } else {
      const sim::ContactState cs = sim::wall_contact(walls_, p.X(), p.Xdot());
      force_ = cs.F_e;
      penetration_ = cs.penetration_m;
    }
  }
  const VecQ& q() const noexcept override { return arm_.q; }
  const VecQ& qdot() const noexcept override { return arm_.qdot; }
  const VecX& X() const noexcept override { return X_; }
  const VecX& Xdot() const noexcept override { return Xdot_; }
  const VecX& true_X() const noexcept override { return arm_.plant->X(); }
  const VecX& true_Xdot() const noexcept override { return arm_.plant->Xdot(); }
  const VecX& force() const noexcept override { return force_; }
  double penetration_m() const noexcept override { return penetration_; }
  void command(const VecQ& tau) noexcept override { arm_.actuator->command(tau); }
  void advance(double t_s, double dt) noexcept override {
    if (device_ != nullptr) device_->tick(dt);  // the person's command for this tick
    arm_.advance(t_s, dt, sub_, tip_.get());
  }
  bool healthy(double limit) const noexcept override { return !arm_.out_of_bounds(limit); }

 private:
  Kind kind_;
  sim::SimulatedArm arm_;
  std::unique_ptr<sim::TipForce> tip_;
  std::vector<sim::Wall> walls_;
  input::DeviceOperator* device_;  // = tip_ when a device drives the leader
  VecX X_, Xdot_, force_;          // the reported tip (a sensor fault moves it) and the side's force
  double penetration_ = 0.0;
  int sub_ = 1;
};

template <class Fn>
auto wrap(const sim::Scenario& sc, const std::string& where, Fn&& fn) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw sim::ScenarioError(sc.file + ": " + where + ": " + e.what());
  }
}

const sim::SideSpec& leader_spec(const sim::Scenario& sc) {
  if (!sc.leader) throw sim::ScenarioError(sc.file + ": leader: missing (a node session needs teleoperation mode)");
  return *sc.leader;
}

SideSetup leader_setup(const sim::Scenario& sc, std::unique_ptr<sim::TipForce> tip, input::DeviceOperator* device) {
  sim::SimulatedArm arm = sim::build_arm(leader_spec(sc), "leader", sc, 1.0 / sc.control_rate_hz);
  SideSetup s;
  s.controller_model = arm.controller_model;
  s.side =
      wrap(sc, "leader", [&] { return std::make_unique<control::LeaderSide>(*arm.controller_model, sc.leader->law); });
  s.robot = std::make_unique<SimulatedRobot>(SimulatedRobot::Kind::leader, std::move(arm), std::move(tip), sc, device);
  return s;
}

}  // namespace

SideSetup make_simulated_leader(const sim::Scenario& sc) {
  return leader_setup(sc, std::make_unique<sim::Operator>(sc.op), nullptr);
}

SideSetup make_device_leader(const sim::Scenario& sc, std::unique_ptr<input::DeviceOperator> op) {
  input::DeviceOperator* device = op.get();
  return leader_setup(sc, std::move(op), device);
}

VecX simulated_leader_start(const sim::Scenario& sc) {
  const sim::SimulatedArm arm = sim::build_arm(leader_spec(sc), "leader", sc, 1.0 / sc.control_rate_hz);
  VecX X = arm.plant->X(), Xdot = arm.plant->Xdot();
  arm.tip(X, Xdot);
  return X;
}

SideSetup make_simulated_follower(const sim::Scenario& sc) {
  sim::SimulatedArm arm = sim::build_arm(sc.follower, "follower", sc, 1.0 / sc.control_rate_hz);
  sim::check_environment(sc, arm.plant->model().task_dim(), arm.plant->model().num_bodies());
  SideSetup s;
  s.controller_model = arm.controller_model;
  s.side = wrap(sc, "follower", [&] {
    return std::make_unique<control::FollowerSide>(*arm.controller_model, sc.follower.law, sc.follower.subtasks);
  });
  s.robot =
      std::make_unique<SimulatedRobot>(SimulatedRobot::Kind::follower, std::move(arm),
                                       std::make_unique<sim::FollowerTipForce>(sc.walls, sc.follower.disturbance), sc);
  return s;
}

}  // namespace teleop::node
