#include "teleop/sim/simulated_arm.hpp"

#include "teleop/model/basis_model.hpp"
#include "teleop/sim/model_factory.hpp"

namespace teleop::sim {

using model::VecQ;
using model::VecX;

namespace {

VecQ to_vecq(const std::vector<double>& v, Eigen::Index n) {
  VecQ q = VecQ::Zero(n);
  for (std::size_t i = 0; i < v.size() && static_cast<Eigen::Index>(i) < n; ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  return q;
}

}  // namespace

void SimulatedArm::measure(double t) noexcept {
  plant->update_kinematics();
  if (fem) {
    fem->to_curvatures(plant->q(), q);
    fem->to_curvatures(plant->qdot(), qdot);
  } else {
    q = plant->q();
    qdot = plant->qdot();
  }
  if (sensor) {
    sensor->apply(t, q, qdot);
    controller_model->compute_kinematics(sensed, q, qdot);
  }
}

void SimulatedArm::tip(VecX& X, VecX& Xdot) const noexcept {
  if (sensor) {
    X = sensed.h;
    Xdot.noalias() = sensed.J * qdot;
  } else {
    X = plant->X();
    Xdot = plant->Xdot();
  }
}

const VecQ& SimulatedArm::plant_torque(const VecQ& tau) noexcept {
  if (!fem) return tau;
  fem->to_joint_torques(tau, tau_plant);
  return tau_plant;
}

void SimulatedArm::advance(double t, double dt, int sub, const TipForce* f) noexcept {
  const double h = dt / sub;
  for (int i = 0; i < sub; ++i) plant->step(t + i * h, h, plant_torque(actuator->advance(h)), f);
}

bool SimulatedArm::out_of_bounds(double limit) const noexcept {
  const Plant& p = *plant;
  return !p.finite() || p.q().cwiseAbs().maxCoeff() > limit || p.qdot().cwiseAbs().maxCoeff() > limit ||
         !p.X().allFinite() || p.X().norm() > limit;
}

SimulatedArm build_arm(const SideSpec& s, const std::string& where, const Scenario& sc, double dt) {
  SimulatedArm r;
  auto truth = s.plant_model ? make_model(*s.plant_model, sc.file + ": " + where + ".plant_model")
                             : make_model(s.model, sc.file + ": " + where + ".model");
  ModelSpec geo = s.model;
  geo.params.clear();
  r.controller_model = make_model(geo, sc.file + ": " + where + ".model");
  const int n = r.controller_model->dof();
  if (static_cast<int>(s.q0.size()) != n)
    throw ScenarioError(sc.file + ": " + where + ".q0: expected " + std::to_string(n) + " entries for " +
                        std::string(r.controller_model->name()) + ", got " + std::to_string(s.q0.size()));
  VecQ q0 = to_vecq(s.q0, n), qd0 = to_vecq(s.qdot0, n);
  // The truth plant, the law and the monitors evaluate these two models at the same state every
  // tick: let them share one evaluation of the unit-parameter terms (bitwise the same results).
  auto* truth_basis = dynamic_cast<model::BasisModel*>(truth.get());
  auto* ctrl_basis = dynamic_cast<model::BasisModel*>(r.controller_model.get());
  if (truth_basis && ctrl_basis) (void)model::share_bases(*truth_basis, *ctrl_basis);
  r.fem = dynamic_cast<const model::FemPlant*>(truth.get());
  if (r.fem) {
    if (r.fem->num_segments() != n)
      throw ScenarioError(sc.file + ": " + where + ".plant_model: FEM segments must match the controller's dof");
    VecQ qs = VecQ::Zero(truth->dof()), qds = VecQ::Zero(truth->dof());
    r.fem->from_curvatures(q0, qs);
    r.fem->from_curvatures(qd0, qds);
    q0 = qs;
    qd0 = qds;
    r.tau_plant = VecQ::Zero(truth->dof());
  } else if (truth->dof() != n) {
    throw ScenarioError(sc.file + ": " + where + ".plant_model: dof differs from the controller's model");
  }
  r.plant = std::make_unique<Plant>(std::move(truth), q0, qd0, sc.integrator);
  r.actuator = std::make_unique<Actuator>(s.actuator, n, dt);
  if (s.sensor_fault.enabled()) {
    if (r.fem) throw ScenarioError(sc.file + ": " + where + ".sensor_fault: not supported with an FEM plant");
    r.sensor.emplace(s.sensor_fault, n);
    r.sensed = r.controller_model->make_data();
  }
  r.measure();
  return r;
}

}  // namespace teleop::sim
