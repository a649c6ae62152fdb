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

namespace teleop::sim {

using model::VecQ;
using model::VecX;

namespace {

VecQ to_vecq(const std::vector<double>& v, Eigen::Index n) {
  VecQ q = VecQ::Zero(n);
  for (std::size_t i = 0; i < v.size() && static_cast<Eigen::Index>(i) < n; ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  return q;
}

struct Robot {
  std::unique_ptr<model::Model> controller_model;  // geometry for the law (Theta enters via Theta_hat)
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Actuator> actuator;
  const model::FemPlant* fem = nullptr;  // truth is the FEM plant: map q and tau (2.5.1)
  VecQ q, qdot, tau_plant;               // measured in controller coordinates; torque in plant ones
  std::optional<SensorFault> sensor;     // sensor_fault: the side sees (and sends) a faulty q
  model::Data sensed;                    // the controller model's kinematics at the faulty q

  void measure(double t = 0.0) noexcept {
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
  // The tip the side reports: the plant's, or where the faulty sensor puts it.
  void tip(VecX& X, VecX& Xdot) const noexcept {
    if (sensor) {
      X = sensed.h;
      Xdot.noalias() = sensed.J * qdot;
    } else {
      X = plant->X();
      Xdot = plant->Xdot();
    }
  }
  const VecQ& plant_torque(const VecQ& tau) noexcept {
    if (!fem) return tau;
    fem->to_joint_torques(tau, tau_plant);
    return tau_plant;
  }
};

Robot build_robot(const SideSpec& s, const std::string& where, const Scenario& sc, double dt) {
  Robot r;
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

bool out_of_bounds(const Plant& p, double limit) {
  return !p.finite() || p.q().cwiseAbs().maxCoeff() > limit || p.qdot().cwiseAbs().maxCoeff() > limit ||
         !p.X().allFinite() || p.X().norm() > limit;
}

}  // namespace

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  const double dt = 1.0 / sc.control_rate_hz;
  const int sub = static_cast<int>(std::lround(sc.plant_rate_hz / sc.control_rate_hz));
  const double h = dt / sub;
  const auto steps = static_cast<std::size_t>(std::llround(sc.duration_s / dt));
  const bool teleop = sc.mode == Mode::kTeleoperation;

  auto wrap = [&](const std::string& where, auto&& fn) {
    try {
      return fn();
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(sc.file + ": " + where + ": " + e.what());
    }
  };

  Robot fol = build_robot(sc.follower, "follower", sc, dt);
  control::LawParams fp = sc.follower.law;
  if (!teleop) fp.velocity_feedforward = true;
  auto fside = wrap("follower", [&] {
    return std::make_unique<control::FollowerSide>(*fol.controller_model, fp, sc.follower.subtasks);
  });
  std::optional<Robot> lead;
  std::unique_ptr<control::LeaderSide> lside;
  if (teleop) {
    lead = build_robot(*sc.leader, "leader", sc, dt);
    lside =
        wrap("leader", [&] { return std::make_unique<control::LeaderSide>(*lead->controller_model, sc.leader->law); });
    if (lead->plant->model().task_dim() != fol.plant->model().task_dim())
      throw ScenarioError(sc.file + ": leader and follower task dimensions differ");
  }
  const int nx = fol.plant->model().task_dim();
  check_environment(sc, nx, fol.plant->model().num_bodies());

  Operator op(sc.op);
  FollowerTipForce ftf(sc.walls, sc.follower.disturbance);

  // Initial messages: each side's initial state, held until the first real one arrives.
  control::StateMsg init_l, init_f;
  init_f.X = fol.plant->X();
  init_f.Xdot = VecX::Zero(nx);
  if (teleop) {
    init_l.X = lead->plant->X();
    init_l.Xdot = VecX::Zero(nx);
  }
  DelayLine l2f(std::make_unique<ConstantDelay>(sc.delay_leader_to_follower_s), dt, init_l);
  DelayLine f2l(std::make_unique<ConstantDelay>(sc.delay_follower_to_leader_s), dt, init_f);

  // Monitors (teleoperation): M from the truth plants (monitor.model: truth), or from Theta^0 as a
  // node must (model: nominal, and always when the truth is the FEM plant).
  std::unique_ptr<SimMonitoring> mon;
  std::unique_ptr<model::Model> nominal_l, nominal_f;
  if (teleop) {
    const bool truth = !lead->fem && !fol.fem && sc.monitoring.settings.model_is_truth;
    if (!truth) {
      nominal_l = lead->controller_model->with_params(sc.leader->law.theta0);
      nominal_f = fol.controller_model->with_params(sc.follower.law.theta0);
    }
    mon = std::make_unique<SimMonitoring>(sc.monitoring, sc, *lead->controller_model, *fol.controller_model,
                                          nominal_l ? *nominal_l : lead->plant->model(),
                                          nominal_f ? *nominal_f : fol.plant->model(), truth, dt, init_l, init_f);
  }
  const bool mon_links = mon && mon->owns_state_links();

  std::unique_ptr<CsvLog> log;
  if (!opt.out_dir.empty()) std::filesystem::create_directories(opt.out_dir);
  if (!opt.out_dir.empty() && opt.write_log)
    log = std::make_unique<CsvLog>(opt.out_dir + "/log.csv", teleop ? lead->controller_model->dof() : 0,
                                   fol.controller_model->dof(), nx, static_cast<bool>(mon));
  const auto log_every =
      static_cast<std::size_t>(std::max(1.0, std::round(sc.control_rate_hz / sc.output.log_rate_hz)));

  SummaryBuilder summary(sc.name, full_schedule(sc.op.schedule, sc.duration_s), !sc.obstacles.empty(),
                         !sc.walls.empty());
  RunResult res;
  TickRecord rec;
  control::StateMsg msg_l, msg_f;
  VecQ tau_l, tau_f;
  double law_time_s = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t k = 0;
  const std::size_t progress_every = std::max<std::size_t>(1, steps / 200);
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    Plant& pf = *fol.plant;
    pf.update_kinematics();
    fol.measure(t);
    msg_f.stamp_s = t;
    msg_f.seq = k;
    fol.tip(msg_f.X, msg_f.Xdot);
    f2l.send(msg_f);
    if (mon) mon->send_state(false, msg_f);
    const auto c0 = std::chrono::steady_clock::now();
    const control::LawOutput* ol = nullptr;
    const control::LawOutput* of = nullptr;
    if (teleop) {
      Plant& pl = *lead->plant;
      pl.update_kinematics();
      lead->measure(t);
      msg_l.stamp_s = t;
      msg_l.seq = k;
      lead->tip(msg_l.X, msg_l.Xdot);
      l2f.send(msg_l);
      mon->send_state(true, msg_l);
      lside->law().set_lambda(mon->lambda(), mon->lambda_dot());
      fside->law().set_lambda(mon->lambda(), mon->lambda_dot());
      ol = &lside->step(
          t, lead->q, lead->qdot,
          mon->leader_reference(mon_links ? mon->receive_state(true, t) : f2l.receive(t), msg_l.X, msg_l.Xdot), dt);
      of =
          &fside->step(t, fol.q, fol.qdot,
                       mon->follower_reference(mon_links ? mon->receive_state(false, t) : l2f.receive(t), msg_f.X), dt);
      rec.reference = pl.X();
    } else {
      const control::RemoteState ref = reference_at(sc.reference, t);
      of = &fside->law().step(fol.q, fol.qdot, ref, dt);
      rec.reference = ref.X;
    }
    law_time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();

    const ContactState cs = wall_contact(sc.walls, fol.plant->X(), fol.plant->Xdot());
    tau_f = of->tau;
    if (teleop) {
      tau_l = ol->tau;
      rec.leader.force = op.force(t, lead->plant->X(), lead->plant->Xdot());
      const VecX fin_f = -cs.F_e;  // F_in,s = -F_e (4.18)
      rec.monitor = mon->after_laws(t, SideTick{ol, lead->q, lead->qdot, rec.leader.force},
                                    SideTick{of, fol.q, fol.qdot, fin_f}, tau_l, tau_f);
      // What the plants get after the supervisor, for the implicit steps' observers.
      lside->law().note_applied_torque(tau_l);
      fside->law().note_applied_torque(tau_f);
    }
    fol.actuator->command(tau_f);
    if (teleop) lead->actuator->command(tau_l);

    rec.t_s = t;
    rec.follower.present = true;
    rec.follower.q = fol.q;
    rec.follower.qdot = fol.qdot;
    rec.follower.tau = tau_f;
    rec.follower.X = pf.X();
    rec.follower.Xdot = pf.Xdot();
    rec.follower.e = of->e;
    rec.follower.robust_inside = of->robust_layer.inside;
    rec.follower.disturbance_inside = of->disturbance_layer.inside;
    rec.follower.saturated = of->limits.saturated;
    rec.follower.implicit_fallback = of->implicit_fallback;
    rec.follower.force = cs.F_e;
    rec.penetration_m = cs.penetration_m;
    rec.min_clearance_m = sc.obstacles.empty() ? std::numeric_limits<double>::infinity()
                                               : clearance(pf.model(), pf.q(), sc.clearance_points, sc.obstacles);
    if (teleop) {
      const Plant& pl = *lead->plant;
      rec.leader.present = true;
      rec.leader.q = lead->q;
      rec.leader.qdot = lead->qdot;
      rec.leader.tau = tau_l;
      rec.leader.X = pl.X();
      rec.leader.Xdot = pl.Xdot();
      rec.leader.e = ol->e;
      rec.leader.robust_inside = ol->robust_layer.inside;
      rec.leader.saturated = ol->limits.saturated;
      rec.leader.implicit_fallback = ol->implicit_fallback;
    } else {
      rec.leader.X = VecX::Zero(nx);
      rec.leader.Xdot = VecX::Zero(nx);
      rec.leader.e = VecX::Zero(nx);
      rec.leader.force = VecX::Zero(nx);
    }
    rec.sync_error_m = (pf.X() - rec.reference).norm();
    summary.add(rec);
    if (opt.on_tick) opt.on_tick(rec);
    if (log && k % log_every == 0) log->write(rec);
    if (opt.stop_when && opt.stop_when(rec)) {
      ++k;
      break;
    }

    if (out_of_bounds(pf, sc.divergence_limit) || !tau_f.allFinite()) {
      res.diverged = true;
      res.divergence_reason = "follower state or torque left the bounds at t=" + std::to_string(t) + " s";
    } else if (teleop && (out_of_bounds(*lead->plant, sc.divergence_limit) || !tau_l.allFinite())) {
      res.diverged = true;
      res.divergence_reason = "leader state or torque left the bounds at t=" + std::to_string(t) + " s";
    }
    if (res.diverged) {
      ++k;
      break;
    }
    for (int i = 0; i < sub; ++i) {
      const double ti = t + i * h;
      pf.step(ti, h, fol.plant_torque(fol.actuator->advance(h)), &ftf);
      if (teleop) lead->plant->step(ti, h, lead->plant_torque(lead->actuator->advance(h)), &op);
    }
    if (opt.progress && k % progress_every == 0) opt.progress(static_cast<double>(k) / static_cast<double>(steps));
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.steps = k;
  res.sim_time_s = static_cast<double>(k) * dt;
  res.control_step_mean_us = k ? 1e6 * law_time_s / static_cast<double>(k) : 0.0;
  if (opt.progress) opt.progress(1.0);
  res.summary = summary.finish(res.sim_time_s, res.wall_s, res.diverged, res.divergence_reason);
  res.summary["control_step_mean_us"] = res.control_step_mean_us;
  res.summary["lambda_T_bar"] = sc.gains.lambda * (sc.delay_leader_to_follower_s + sc.delay_follower_to_leader_s);
  if (mon) res.summary["monitor"] = mon->summary();
  res.phases = summary.phases();
  if (!opt.out_dir.empty()) {
    std::ofstream(opt.out_dir + "/summary.json") << res.summary.dump(2) << "\n";
    if (log) {
      const auto header = log->header();
      log.reset();  // flush before gnuplot reads it
      if (opt.plots && sc.output.plots) {
        write_plots(opt.out_dir, header, sc);
        if (mon) write_monitor_plot(opt.out_dir, header, sc);
      }
    }
  }
  return res;
}

}  // namespace teleop::sim
