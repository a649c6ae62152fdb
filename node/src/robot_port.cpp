#include "teleop/node/robot_port.hpp"

#include <stdexcept>

#include "teleop/sim/actuator.hpp"
#include "teleop/sim/environment.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/operator.hpp"
#include "teleop/sim/plant.hpp"

namespace teleop::node {

using model::VecQ;
using model::VecX;

namespace {

VecQ to_vecq(const std::vector<double>& v, Eigen::Index n) {
  VecQ q = VecQ::Zero(n);
  for (std::size_t i = 0; i < v.size() && static_cast<Eigen::Index>(i) < n; ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  return q;
}

// A truth plant at the scenario's plant rate with the actuator between command and plant,
// exactly as sim's runner steps it (same sub-steps, same tip forces).
class SimulatedRobot final : public RobotPort {
 public:
  enum class Kind { leader, follower };
  SimulatedRobot(Kind kind, std::unique_ptr<sim::Plant> plant, std::unique_ptr<sim::Actuator> act,
                 std::unique_ptr<sim::TipForce> tip, const sim::Scenario& sc, input::DeviceOperator* device = nullptr)
      : kind_(kind),
        plant_(std::move(plant)),
        act_(std::move(act)),
        tip_(std::move(tip)),
        walls_(sc.walls),
        device_(device) {
    sub_ = std::max(1, static_cast<int>(std::lround(sc.plant_rate_hz / sc.control_rate_hz)));
    force_ = VecX::Zero(plant_->model().task_dim());
    plant_->update_kinematics();
  }
  int dof() const noexcept override { return plant_->model().dof(); }
  int task_dim() const noexcept override { return plant_->model().task_dim(); }
  void measure(double t_s) noexcept override {
    plant_->update_kinematics();
    if (kind_ == Kind::leader) {
      force_ = tip_->force(t_s, plant_->X(), plant_->Xdot());
    } else {
      const sim::ContactState cs = sim::wall_contact(walls_, plant_->X(), plant_->Xdot());
      force_ = cs.F_e;
      penetration_ = cs.penetration_m;
    }
  }
  const VecQ& q() const noexcept override { return plant_->q(); }
  const VecQ& qdot() const noexcept override { return plant_->qdot(); }
  const VecX& X() const noexcept override { return plant_->X(); }
  const VecX& Xdot() const noexcept override { return plant_->Xdot(); }
  const VecX& force() const noexcept override { return force_; }
  double penetration_m() const noexcept override { return penetration_; }
  void command(const VecQ& tau) noexcept override { act_->command(tau); }
  void advance(double t_s, double dt) noexcept override {
    if (device_ != nullptr) device_->tick(dt);  // the person's command for this tick
    const double h = dt / sub_;
    for (int i = 0; i < sub_; ++i) plant_->step(t_s + i * h, h, act_->advance(h), tip_.get());
  }
  bool healthy(double limit) const noexcept override {
    return plant_->finite() && plant_->q().cwiseAbs().maxCoeff() <= limit &&
           plant_->qdot().cwiseAbs().maxCoeff() <= limit && plant_->X().allFinite() && plant_->X().norm() <= limit;
  }

 private:
  Kind kind_;
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<sim::Actuator> act_;
  std::unique_ptr<sim::TipForce> tip_;
  std::vector<sim::Wall> walls_;
  input::DeviceOperator* device_;  // = tip_ when a device drives the leader
  VecX force_;
  double penetration_ = 0.0;
  int sub_ = 1;
};

struct Built {
  std::unique_ptr<model::Model> controller_model;
  std::unique_ptr<sim::Plant> plant;
  std::unique_ptr<sim::Actuator> actuator;
};

// Same construction as sim's runner (truth plant + geometry-only controller model).
Built build(const sim::SideSpec& s, const std::string& where, const sim::Scenario& sc) {
  Built b;
  auto truth = sim::make_model(s.model, sc.file + ": " + where + ".model");
  sim::ModelSpec geo = s.model;
  geo.params.clear();
  b.controller_model = sim::make_model(geo, sc.file + ": " + where + ".model");
  const int n = truth->dof();
  if (static_cast<int>(s.q0.size()) != n)
    throw sim::ScenarioError(sc.file + ": " + where + ".q0: expected " + std::to_string(n) + " entries, got " +
                             std::to_string(s.q0.size()));
  b.plant = std::make_unique<sim::Plant>(std::move(truth), to_vecq(s.q0, n), to_vecq(s.qdot0, n), sc.integrator);
  b.actuator = std::make_unique<sim::Actuator>(s.actuator, n, 1.0 / sc.control_rate_hz);
  return b;
}

template <class Fn>
auto wrap(const sim::Scenario& sc, const std::string& where, Fn&& fn) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw sim::ScenarioError(sc.file + ": " + where + ": " + e.what());
  }
}

}  // namespace

SideSetup make_simulated_leader(const sim::Scenario& sc) {
  if (!sc.leader) throw sim::ScenarioError(sc.file + ": leader: missing (a node session needs teleoperation mode)");
  Built b = build(*sc.leader, "leader", sc);
  SideSetup s;
  s.side =
      wrap(sc, "leader", [&] { return std::make_unique<control::LeaderSide>(*b.controller_model, sc.leader->law); });
  s.controller_model = std::move(b.controller_model);
  s.robot = std::make_unique<SimulatedRobot>(SimulatedRobot::Kind::leader, std::move(b.plant), std::move(b.actuator),
                                             std::make_unique<sim::Operator>(sc.op), sc);
  return s;
}

SideSetup make_device_leader(const sim::Scenario& sc, std::unique_ptr<input::DeviceOperator> op) {
  if (!sc.leader) throw sim::ScenarioError(sc.file + ": leader: missing (a node session needs teleoperation mode)");
  Built b = build(*sc.leader, "leader", sc);
  SideSetup s;
  s.side =
      wrap(sc, "leader", [&] { return std::make_unique<control::LeaderSide>(*b.controller_model, sc.leader->law); });
  s.controller_model = std::move(b.controller_model);
  input::DeviceOperator* device = op.get();
  s.robot = std::make_unique<SimulatedRobot>(SimulatedRobot::Kind::leader, std::move(b.plant), std::move(b.actuator),
                                             std::move(op), sc, device);
  return s;
}

VecX simulated_leader_start(const sim::Scenario& sc) {
  if (!sc.leader) throw sim::ScenarioError(sc.file + ": leader: missing (a node session needs teleoperation mode)");
  Built b = build(*sc.leader, "leader", sc);
  b.plant->update_kinematics();
  return b.plant->X();
}

SideSetup make_simulated_follower(const sim::Scenario& sc) {
  Built b = build(sc.follower, "follower", sc);
  sim::check_environment(sc, b.plant->model().task_dim(), b.plant->model().num_bodies());
  SideSetup s;
  s.side = wrap(sc, "follower", [&] {
    return std::make_unique<control::FollowerSide>(*b.controller_model, sc.follower.law, sc.follower.subtasks);
  });
  s.controller_model = std::move(b.controller_model);
  s.robot =
      std::make_unique<SimulatedRobot>(SimulatedRobot::Kind::follower, std::move(b.plant), std::move(b.actuator),
                                       std::make_unique<sim::FollowerTipForce>(sc.walls, sc.follower.disturbance), sc);
  return s;
}

}  // namespace teleop::node
