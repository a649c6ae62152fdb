#include "teleop/sim/runner.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "teleop/control/sides.hpp"
#include "teleop/model/basis_model.hpp"
#include "teleop/model/fem_plant.hpp"
#include "teleop/sim/actuator.hpp"
#include "teleop/sim/delay_line.hpp"
#include "teleop/sim/log_writer.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/monitoring.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/sim/plots.hpp"
#include "teleop/sim/reference.hpp"
#include "teleop/sim/sensor_fault.hpp"
#include "teleop/sim/simulated_arm.hpp"

namespace teleop::sim {

using model::VecQ;
using model::VecX;

namespace {

double clearance(const model::Model& m, const VecQ& q, const std::vector<control::BodyPoint>& pts,
                 const std::vector<VecX>& obstacles) {
  double d = std::numeric_limits<double>::infinity();
  VecX p;
  model::MatXQ jp;
  for (const auto& bp : pts) {
    m.body_point(q, bp.body, bp.s, p, jp);
    for (const auto& o : obstacles) d = std::min(d, (p - o).norm());
  }
  return d;
}

// One teleop_sim run: both sides (or the follower alone, tracking), their delay lines and
// monitors, stepped tick by tick; the same per-side arm as the nodes' (simulated_arm.hpp).
class ScenarioRun {
 public:
  ScenarioRun(const Scenario& sc, const RunOptions& opt);
  RunResult run();

 private:
  template <class Fn>
  auto wrap(const std::string& where, Fn&& fn) const {
    try {
      return fn();
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(sc_.file + ": " + where + ": " + e.what());
    }
  }
  void build_leader();
  void build_monitoring();
  // One control tick at step k; false ends the run there (stop_when or a divergence).
  bool tick(std::size_t k);
  void run_laws(double t, std::size_t k);
  void record(double t, const ContactState& cs);
  void write_outputs();

  const Scenario& sc_;
  const RunOptions& opt_;
  const double dt_;
  const int sub_;
  const std::size_t steps_;
  const bool teleop_;
  SimulatedArm fol_;
  std::unique_ptr<control::FollowerSide> fside_;
  std::optional<SimulatedArm> lead_;
  std::unique_ptr<control::LeaderSide> lside_;
  int nx_ = 0;
  Operator op_;
  FollowerTipForce ftf_;
  // Initial messages: each side's initial state, held until the first real one arrives.
  control::StateMsg init_l_, init_f_;
  std::optional<DelayLine> l2f_, f2l_;
  std::unique_ptr<model::Model> nominal_l_, nominal_f_;
  std::unique_ptr<SimMonitoring> mon_;
  bool mon_links_ = false;
  std::unique_ptr<CsvLog> log_;
  std::size_t log_every_ = 1;
  SummaryBuilder summary_;
  RunResult res_;
  TickRecord rec_;
  control::StateMsg msg_l_, msg_f_;
  const control::LawOutput* ol_ = nullptr;
  const control::LawOutput* of_ = nullptr;
  VecQ tau_l_, tau_f_;
  double law_time_s_ = 0.0;
};

ScenarioRun::ScenarioRun(const Scenario& sc, const RunOptions& opt)
    : sc_(sc),
      opt_(opt),
      dt_(1.0 / sc.control_rate_hz),
      sub_(static_cast<int>(std::lround(sc.plant_rate_hz / sc.control_rate_hz))),
      steps_(static_cast<std::size_t>(std::llround(sc.duration_s / dt_))),
      teleop_(sc.mode == Mode::kTeleoperation),
      fol_(build_arm(sc.follower, "follower", sc, dt_)),
      op_(sc.op),
      ftf_(sc.walls, sc.follower.disturbance),
      summary_(sc.name, full_schedule(sc.op.schedule, sc.duration_s), !sc.obstacles.empty(), !sc.walls.empty()) {
  control::LawParams fp = sc.follower.law;
  if (!teleop_) fp.velocity_feedforward = true;
  fside_ = wrap("follower", [&] {
    return std::make_unique<control::FollowerSide>(*fol_.controller_model, fp, sc.follower.subtasks);
  });
  if (teleop_) build_leader();
  nx_ = fol_.plant->model().task_dim();
  check_environment(sc, nx_, fol_.plant->model().num_bodies());
  init_f_.X = fol_.plant->X();
  init_f_.Xdot = VecX::Zero(nx_);
  if (teleop_) {
    init_l_.X = lead_->plant->X();
    init_l_.Xdot = VecX::Zero(nx_);
  }
  l2f_.emplace(std::make_unique<ConstantDelay>(sc.delay_leader_to_follower_s), dt_, init_l_);
  f2l_.emplace(std::make_unique<ConstantDelay>(sc.delay_follower_to_leader_s), dt_, init_f_);
  if (teleop_) build_monitoring();
  if (!opt.out_dir.empty()) std::filesystem::create_directories(opt.out_dir);
  if (!opt.out_dir.empty() && opt.write_log)
    log_ = std::make_unique<CsvLog>(opt.out_dir + "/log.csv", teleop_ ? lead_->controller_model->dof() : 0,
                                    fol_.controller_model->dof(), nx_, static_cast<bool>(mon_));
  log_every_ = static_cast<std::size_t>(std::max(1.0, std::round(sc.control_rate_hz / sc.output.log_rate_hz)));
}

void ScenarioRun::build_leader() {
  lead_ = build_arm(*sc_.leader, "leader", sc_, dt_);
  lside_ =
      wrap("leader", [&] { return std::make_unique<control::LeaderSide>(*lead_->controller_model, sc_.leader->law); });
  if (lead_->plant->model().task_dim() != fol_.plant->model().task_dim())
    throw ScenarioError(sc_.file + ": leader and follower task dimensions differ");
}

// Monitors (teleoperation): M from the truth plants (monitor.model: truth), or from Theta^0 as a
// node must (model: nominal, and always when the truth is the FEM plant).
void ScenarioRun::build_monitoring() {
  const bool truth = !lead_->fem && !fol_.fem && sc_.monitoring.settings.model_is_truth;
  if (!truth) {
    nominal_l_ = lead_->controller_model->with_params(sc_.leader->law.theta0);
    nominal_f_ = fol_.controller_model->with_params(sc_.follower.law.theta0);
  }
  mon_ = std::make_unique<SimMonitoring>(sc_.monitoring, sc_, *lead_->controller_model, *fol_.controller_model,
                                         nominal_l_ ? *nominal_l_ : lead_->plant->model(),
                                         nominal_f_ ? *nominal_f_ : fol_.plant->model(), truth, dt_, init_l_, init_f_);
  mon_links_ = mon_->owns_state_links();
}

void ScenarioRun::run_laws(double t, std::size_t k) {
  if (!teleop_) {
    const control::RemoteState ref = reference_at(sc_.reference, t);
    of_ = &fside_->law().step(fol_.q, fol_.qdot, ref, dt_);
    rec_.reference = ref.X;
    return;
  }
  SimMonitoring& mon = *mon_;
  lead_->measure(t);
  msg_l_.stamp_s = t;
  msg_l_.seq = k;
  lead_->tip(msg_l_.X, msg_l_.Xdot);
  l2f_->send(msg_l_);
  mon.send_state(true, msg_l_);
  lside_->law().set_lambda(mon.lambda(), mon.lambda_dot());
  fside_->law().set_lambda(mon.lambda(), mon.lambda_dot());
  ol_ = &lside_->step(
      t, lead_->q, lead_->qdot,
      mon.leader_reference(mon_links_ ? mon.receive_state(true, t) : f2l_->receive(t), msg_l_.X, msg_l_.Xdot), dt_);
  of_ =
      &fside_->step(t, fol_.q, fol_.qdot,
                    mon.follower_reference(mon_links_ ? mon.receive_state(false, t) : l2f_->receive(t), msg_f_.X), dt_);
  rec_.reference = lead_->plant->X();
}

bool ScenarioRun::tick(std::size_t k) {
  const double t = static_cast<double>(k) * dt_;
  fol_.measure(t);
  msg_f_.stamp_s = t;
  msg_f_.seq = k;
  fol_.tip(msg_f_.X, msg_f_.Xdot);
  f2l_->send(msg_f_);
  if (mon_) mon_->send_state(false, msg_f_);
  const auto c0 = std::chrono::steady_clock::now();
  run_laws(t, k);
  law_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();

  const ContactState cs = wall_contact(sc_.walls, fol_.plant->X(), fol_.plant->Xdot());
  tau_f_ = of_->tau;
  if (teleop_) {
    tau_l_ = ol_->tau;
    rec_.leader.force = op_.force(t, lead_->plant->X(), lead_->plant->Xdot());
    const VecX fin_f = -cs.F_e;  // F_in,s = -F_e (4.18)
    rec_.monitor = mon_->after_laws(t, SideTick{ol_, lead_->q, lead_->qdot, rec_.leader.force},
                                    SideTick{of_, fol_.q, fol_.qdot, fin_f}, tau_l_, tau_f_);
    // What the plants get after the supervisor, for the implicit steps' observers.
    lside_->law().note_applied_torque(tau_l_);
    fside_->law().note_applied_torque(tau_f_);
  }
  fol_.actuator->command(tau_f_);
  if (teleop_) lead_->actuator->command(tau_l_);
  record(t, cs);
  summary_.add(rec_);
  if (opt_.on_tick) opt_.on_tick(rec_);
  if (log_ && k % log_every_ == 0) log_->write(rec_);
  if (opt_.stop_when && opt_.stop_when(rec_)) return false;

  if (fol_.out_of_bounds(sc_.divergence_limit) || !tau_f_.allFinite()) {
    res_.diverged = true;
    res_.divergence_reason = "follower state or torque left the bounds at t=" + std::to_string(t) + " s";
  } else if (teleop_ && (lead_->out_of_bounds(sc_.divergence_limit) || !tau_l_.allFinite())) {
    res_.diverged = true;
    res_.divergence_reason = "leader state or torque left the bounds at t=" + std::to_string(t) + " s";
  }
  if (res_.diverged) return false;
  fol_.advance(t, dt_, sub_, &ftf_);  // the two plants are independent: one after the other
  if (teleop_) lead_->advance(t, dt_, sub_, &op_);
  return true;
}

void ScenarioRun::record(double t, const ContactState& cs) {
  const Plant& pf = *fol_.plant;
  rec_.t_s = t;
  rec_.follower.present = true;
  rec_.follower.q = fol_.q;
  rec_.follower.qdot = fol_.qdot;
  rec_.follower.tau = tau_f_;
  rec_.follower.X = pf.X();
  rec_.follower.Xdot = pf.Xdot();
  rec_.follower.e = of_->e;
  rec_.follower.robust_inside = of_->robust_layer.inside;
  rec_.follower.disturbance_inside = of_->disturbance_layer.inside;
  rec_.follower.saturated = of_->limits.saturated;
  rec_.follower.implicit_fallback = of_->implicit_fallback;
  rec_.follower.force = cs.F_e;
  rec_.penetration_m = cs.penetration_m;
  rec_.min_clearance_m = sc_.obstacles.empty() ? std::numeric_limits<double>::infinity()
                                               : clearance(pf.model(), pf.q(), sc_.clearance_points, sc_.obstacles);
  if (teleop_) {
    const Plant& pl = *lead_->plant;
    rec_.leader.present = true;
    rec_.leader.q = lead_->q;
    rec_.leader.qdot = lead_->qdot;
    rec_.leader.tau = tau_l_;
    rec_.leader.X = pl.X();
    rec_.leader.Xdot = pl.Xdot();
    rec_.leader.e = ol_->e;
    rec_.leader.robust_inside = ol_->robust_layer.inside;
    rec_.leader.saturated = ol_->limits.saturated;
    rec_.leader.implicit_fallback = ol_->implicit_fallback;
  } else {
    rec_.leader.X = VecX::Zero(nx_);
    rec_.leader.Xdot = VecX::Zero(nx_);
    rec_.leader.e = VecX::Zero(nx_);
    rec_.leader.force = VecX::Zero(nx_);
  }
  rec_.sync_error_m = (pf.X() - rec_.reference).norm();
}

RunResult ScenarioRun::run() {
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t k = 0;
  const std::size_t progress_every = std::max<std::size_t>(1, steps_ / 200);
  for (; k < steps_; ++k) {
    if (!tick(k)) {
      ++k;
      break;
    }
    if (opt_.progress && k % progress_every == 0) opt_.progress(static_cast<double>(k) / static_cast<double>(steps_));
  }
  res_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res_.steps = k;
  res_.sim_time_s = static_cast<double>(k) * dt_;
  res_.control_step_mean_us = k ? 1e6 * law_time_s_ / static_cast<double>(k) : 0.0;
  if (opt_.progress) opt_.progress(1.0);
  res_.summary = summary_.finish(res_.sim_time_s, res_.wall_s, res_.diverged, res_.divergence_reason);
  res_.summary["control_step_mean_us"] = res_.control_step_mean_us;
  res_.summary["lambda_T_bar"] = sc_.gains.lambda * (sc_.delay_leader_to_follower_s + sc_.delay_follower_to_leader_s);
  if (mon_) res_.summary["monitor"] = mon_->summary();
  res_.phases = summary_.phases();
  write_outputs();
  return std::move(res_);
}

void ScenarioRun::write_outputs() {
  if (opt_.out_dir.empty()) return;
  std::ofstream(opt_.out_dir + "/summary.json") << res_.summary.dump(2) << "\n";
  if (!log_) return;
  const auto header = log_->header();
  log_.reset();  // flush before gnuplot reads it
  if (opt_.plots && sc_.output.plots) {
    write_plots(opt_.out_dir, header, sc_);
    if (mon_) write_monitor_plot(opt_.out_dir, header, sc_);
  }
}

}  // namespace

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) { return ScenarioRun(sc, opt).run(); }

}  // namespace teleop::sim
