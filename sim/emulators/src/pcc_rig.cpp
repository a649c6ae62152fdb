#include "teleop/sim/emulators/pcc_rig.hpp"

#include <cmath>

#include "teleop/sim/model_factory.hpp"

namespace teleop::sim::emulators {

namespace {

model::VecQ to_vecq(const std::vector<double>& v, int n) {
  model::VecQ q = model::VecQ::Zero(n);
  for (int i = 0; i < n && static_cast<std::size_t>(i) < v.size(); ++i) q[i] = v[static_cast<std::size_t>(i)];
  return q;
}

std::unique_ptr<Plant> make_plant(const Scenario& sc, model::VecQ& q0, model::VecQ& qdot0, double& length) {
  const FollowerSpec& f = sc.follower;
  const bool other_truth = f.plant_model.has_value();
  auto truth = make_model(other_truth ? *f.plant_model : f.model,
                          sc.file + (other_truth ? ": follower.plant_model" : ": follower.model"));
  const int n = truth->dof();
  const auto fail = [&](const std::string& why) { throw ScenarioError(sc.file + ": follower: " + why); };
  if (truth->task_dim() != 2 || truth->num_bodies() != n)
    fail("the emulated rig is a planar PCC arm (one curvature per segment); '" + std::string(truth->name()) +
         "' is not");
  if (f.q0.size() != static_cast<std::size_t>(n))
    fail("q0: expected " + std::to_string(n) + " entries, got " + std::to_string(f.q0.size()));
  // Segment lengths from the model itself (straight arm), so the markers sit on its backbone.
  const model::VecQ zero = model::VecQ::Zero(n);
  model::VecX a, b;
  model::MatXQ jp;
  for (int i = 0; i < n; ++i) {
    truth->body_point(zero, i, 0.0, a, jp);
    truth->body_point(zero, i, 1.0, b, jp);
    const double li = (b - a).norm();
    if (i == 0) length = li;
    if (!(li > 0) || std::abs(li - length) > 1e-9 * length)
      fail("the marker layout needs equal segment lengths; segment " + std::to_string(i + 1) + " is " +
           std::to_string(li) + " m, segment 1 " + std::to_string(length) + " m");
  }
  q0 = to_vecq(f.q0, n);
  qdot0 = to_vecq(f.qdot0, n);
  return std::make_unique<Plant>(std::move(truth), q0, qdot0, sc.integrator);
}

}  // namespace

PccRig::PccRig(const Scenario& sc, PneumaticValvesConfig valves)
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
  plant_ = std::make_unique<Plant>(plant_->model().with_params(plant_->model().params()), q0_, qdot0_, sc_.integrator);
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

}  // namespace teleop::sim::emulators
