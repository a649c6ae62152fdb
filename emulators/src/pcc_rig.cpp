#include "teleop/emulators/pcc_rig.hpp"

#include <cmath>

#include "teleop/sim/simulated_arm.hpp"

namespace teleop::emulators {

namespace {

// The follower's truth exactly as teleop_sim and `teleop_follower --plant sim` build it
// (sim::build_arm: plant_model or model, true Theta, q0, integrator), checked for what the
// marker layout needs.
std::unique_ptr<sim::Plant> make_plant(const sim::Scenario& sc, model::VecQ& q0, model::VecQ& qdot0, double& length) {
  sim::SimulatedArm arm = sim::build_arm(sc.follower, "follower", sc, 1.0 / sc.control_rate_hz);
  const model::Model& truth = arm.plant->model();
  const int n = truth.dof();
  const auto fail = [&](const std::string& why) { throw sim::ScenarioError(sc.file + ": follower: " + why); };
  if (truth.task_dim() != 2 || truth.num_bodies() != n)
    fail("the emulated rig is a planar PCC arm (one curvature per segment); '" + std::string(truth.name()) +
         "' is not");
  // Segment lengths from the model itself (straight arm), so the markers sit on its backbone.
  const model::VecQ zero = model::VecQ::Zero(n);
  model::VecX a, b;
  model::MatXQ jp;
  for (int i = 0; i < n; ++i) {
    truth.body_point(zero, i, 0.0, a, jp);
    truth.body_point(zero, i, 1.0, b, jp);
    const double li = (b - a).norm();
    if (i == 0) length = li;
    if (!(li > 0) || std::abs(li - length) > 1e-9 * length)
      fail("the marker layout needs equal segment lengths; segment " + std::to_string(i + 1) + " is " +
           std::to_string(li) + " m, segment 1 " + std::to_string(length) + " m");
  }
  q0 = arm.plant->q();
  qdot0 = arm.plant->qdot();
  return std::move(arm.plant);
}

}  // namespace

PccRig::PccRig(const sim::Scenario& sc, PneumaticValvesConfig valves)
    : sc_(sc), plant_(make_plant(sc_, q0_, qdot0_, segment_length_m_)), valves_([&] {
        valves.segments = plant_->model().dof();
        return valves;
      }()) {
  // The plant advances at the scenario's plant rate, as the node's simulated follower does.
  sub_ = std::max(1, static_cast<int>(std::lround(sc_.plant_rate_hz * kSubstep)));
  tau_ = model::VecQ::Zero(plant_->model().dof());
  reset();
}

void PccRig::reset() {
  plant_ =
      std::make_unique<sim::Plant>(plant_->model().with_params(plant_->model().params()), q0_, qdot0_, sc_.integrator);
  valves_.reset(kSubstep);
  t_ = 0;
}

void PccRig::step(std::span<const std::uint16_t> channel_duty) noexcept {
  valves_.substep(kSubstep, channel_duty);
  for (Eigen::Index i = 0; i < tau_.size(); ++i) tau_[i] = valves_.torque_nm()[static_cast<std::size_t>(i)];
  const double h = kSubstep / sub_;
  for (int k = 0; k < sub_; ++k) plant_->step(t_ + k * h, h, tau_, nullptr);
  t_ += kSubstep;
}

}  // namespace teleop::emulators
