// A simulation scenario as typed structs, parsed once from YAML. Every key is checked:
// an unknown key or a wrong type stops with "<file>: <dotted.key>: <why>".
// --set overrides (dotted.key=value, value in YAML syntax) are applied before parsing.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "teleop/control/params.hpp"
#include "teleop/sim/actuator.hpp"
#include "teleop/sim/environment.hpp"
#include "teleop/sim/monitoring.hpp"
#include "teleop/sim/operator.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/sim/sensor_fault.hpp"

namespace teleop::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which robot and its true parameters. Built by make_model() (model_factory.hpp).
struct ModelSpec {
  std::string preset;                     // a name the model factory knows
  std::map<std::string, double> options;  // preset options (link radius, base angle, ...)
  std::vector<double> params;             // true Theta (empty = the preset's own)
};

struct SideSpec {
  ModelSpec model;                       // the controller's robot (and the truth unless plant_model)
  std::optional<ModelSpec> plant_model;  // a different truth plant, e.g. fem3_sim (2.5.1)
  std::vector<double> q0, qdot0;         // qdot0 empty = zero
  control::LawParams law;                // lambda/k_r/k_J copied from Scenario::gains
  ActuatorParams actuator;
  SensorFaultParams sensor_fault;  // sensor_fault: a faulty measurement of q (evaluation of the monitors)
};

struct FollowerSpec : SideSpec {
  control::SubtaskParams subtasks;
  Disturbance disturbance;  // w_s(t) acting on the tip (4.18)
};

// Reference for tracking without a leader (Ch. 3.4): piecewise, per axis
// x_i(t) = offset_i + sin_amp_i sin(omega_i t) + cos_amp_i cos(omega_i t) from start_s on.
struct ReferenceSegment {
  double start_s = 0.0;
  std::vector<double> offset, sin_amp, cos_amp, omega;
};

struct ReferenceSpec {
  std::vector<ReferenceSegment> segments;
};

struct Gains {
  double lambda = 1.0;
  double k_r = 1.0;
  double k_J = 0.1;
};

struct OutputSpec {
  double log_rate_hz = 100.0;  // rows per simulated second in log.csv
  bool plots = true;
};

enum class Mode { kTeleoperation, kTracking };

struct Scenario {
  std::string file;  // where it came from (for messages)
  std::string name;
  std::string description;
  Mode mode = Mode::kTeleoperation;
  double duration_s = 10.0;
  double control_rate_hz = 1000.0;
  double plant_rate_hz = 5000.0;
  Integrator integrator = Integrator::kRk4;
  control::LawKind law = control::LawKind::kRobust;
  // How both laws are evaluated over a control period (a side may override it); implicit by default.
  control::Discretization discretization = control::Discretization::kImplicit;
  Gains gains;
  double delay_leader_to_follower_s = 0.0;  // T_r
  double delay_follower_to_leader_s = 0.0;  // T_s
  std::optional<SideSpec> leader;           // absent in tracking mode
  FollowerSpec follower;
  OperatorParams op;
  std::vector<Wall> walls;
  std::vector<model::VecX> obstacles;                // for clearance reporting (and avoidance)
  std::vector<control::BodyPoint> clearance_points;  // points checked against obstacles
  ReferenceSpec reference;
  double divergence_limit = 1e3;  // |q|, |qdot| or |X| beyond this ends the run as diverged
  OutputSpec output;
  MonitoringSpec monitoring;  // monitor:, link:, playout: (docs/monitoring_in_sim.md)
};

// Parses file, applying overrides ("a.b.c=value"). Throws ScenarioError.
Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides = {});
// The same from YAML text (file is used only in messages).
Scenario parse_scenario(const std::string& yaml_text, const std::string& file,
                        const std::vector<std::string>& overrides = {});

// The environment against the follower's model, which the loader cannot see: every wall normal
// and obstacle has task_dim coordinates, every clearance point names one of num_bodies bodies.
// (A 3-D wall normal dotted with a 2-D tip read past the tip's end.) Throws ScenarioError.
void check_environment(const Scenario& sc, int task_dim, int num_bodies);

}  // namespace teleop::sim
