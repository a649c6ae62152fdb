#include <algorithm>
#include <cmath>

#include "teleop/monitor/supervisor_actions.hpp"
#include "teleop/sim/monitoring.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

using model::MatQ;
using model::VecQ;
using model::VecX;

MonitoringSpec parse_monitoring_spec(const YAML::Node& monitor, const YAML::Node& link, const YAML::Node& playout,
                                     const std::string& file) {
  MonitoringSpec s;
  try {
    if (monitor && !monitor.IsNull()) {
      if (!monitor.IsMap()) throw ScenarioError(file + ": monitor: expected a mapping");
      // Our own keys are taken out; the rest is core/monitor's section (it rejects unknown keys).
      YAML::Node rest = YAML::Clone(monitor);
      if (rest["supervise"]) {
        try {
          s.supervise = rest["supervise"].as<bool>();
        } catch (const YAML::Exception&) {
          throw ScenarioError(file + ": monitor.supervise: expected true or false");
        }
        rest.remove("supervise");
      }
      for (const char* k : {"peer_timeout_s", "peer_timeout_ms"}) {
        if (!rest[k]) continue;
        double v = 0;
        try {
          v = rest[k].as<double>();
        } catch (const YAML::Exception&) {
          throw ScenarioError(file + ": monitor." + k + ": expected a number");
        }
        if (!(v > 0)) throw ScenarioError(file + ": monitor." + k + ": must be > 0");
        s.peer_timeout_s = std::string(k).ends_with("_ms") ? v * 1e-3 : v;
        rest.remove(k);
      }
      s.settings = monitor::parse_monitor_settings(rest, file, "monitor");
    }
    if (link && !link.IsNull()) s.link = delay::parse_link_profiles(link, file, "link");
    if (playout && !playout.IsNull()) {
      if (playout.IsScalar()) {  // "playout: true" = defaults
        bool on = false;
        try {
          on = playout.as<bool>();
        } catch (const YAML::Exception&) {
          throw ScenarioError(file + ": playout: expected a mapping or true/false");
        }
        if (on) s.playout = delay::PlayoutConfig{};
      } else {
        s.playout = delay::parse_playout_config(playout, file, "playout");
      }
    }
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw ScenarioError(e.what());
  }
  return s;
}

monitor::RtsbtParams monitor_params(const Scenario& sc, int task_dim) {
  const control::LawParams& lp = sc.leader->law;
  const control::LawParams& fp = sc.follower.law;
  // RtsbtParams from the gains (Ch. 4.3); xi = sum eps_i gamma_i / 4 (+ vareps eta / 4), SEED_NOTES 4.
  monitor::RtsbtParams P;
  P.lambda = sc.gains.lambda;
  P.k_p = sc.gains.k_r;
  P.k_J = sc.gains.k_J;
  P.tbar_s = sc.delay_follower_to_leader_s;
  P.tbar_r = sc.delay_leader_to_follower_s;
  P.xi = 0.25 * (lp.robust.gamma * lp.robust.epsilon + fp.robust.gamma * fp.robust.epsilon);
  if (lp.disturbance.enabled) P.xi += 0.25 * lp.disturbance.eta * lp.disturbance.varepsilon;
  if (fp.disturbance.enabled) P.xi += 0.25 * fp.disturbance.eta * fp.disturbance.varepsilon;
  // Cor. 4.1.2: the operator force saturates per axis, so ||F_h|| <= force_max sqrt(n_x);
  // walls have no force bound (mu_e stays 0: use the bound check in free phases there).
  if (!sc.op.schedule.empty() && std::isfinite(sc.op.force_max))
    P.mu_h = sc.op.force_max * std::sqrt(static_cast<double>(task_dim));
  P.k_s_min = fp.K.minCoeff();
  P.k_r_min = lp.K.minCoeff();
  return P;
}

namespace {

struct TermsPacket {
  double stamp_s = 0.0;
  VecX X;
  std::array<double, monitor::LocalTerms::kPacked> terms{};
  double e_in = 0.0;                          // passivity observer: this side's E_in at stamp
  monitor::Mode mode = monitor::Mode::kSync;  // the sender's supervisor at stamp (the nodes' MonitorReport.mode)
};

struct StateLerp {
  void operator()(const control::StateMsg& a, const control::StateMsg& b, double alpha,
                  control::StateMsg& out) const noexcept {
    out.stamp_s = a.stamp_s + alpha * (b.stamp_s - a.stamp_s);
    out.seq = alpha < 0.5 ? a.seq : b.seq;
    out.X = a.X + alpha * (b.X - a.X);
    out.Xdot = a.Xdot + alpha * (b.Xdot - a.Xdot);
  }
};

std::int64_t to_ns(double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); }

// One direction: the state (when the link is ours) and the storage terms, over two delay
// lines with the same profile and seed, so every sample of both has the same fate.
struct Direction {
  double tbar = 0.0;  // the bound Tbar_i (scenario delay): playout target, monitor window
  std::unique_ptr<delay::DelayLine<control::StateMsg>> state;
  std::unique_ptr<delay::DelayLine<TermsPacket>> terms;
  std::unique_ptr<delay::PlayoutBuffer<control::StateMsg, StateLerp>> playout;
  control::StateMsg newest, out;
  double last_arrival_s = -1.0;
  double peak_delay_s = 0.0;                       // decaying peak of measured delays (lambda scheduler input)
  double e_in_peer = 0.0;                          // latest E_in received
  monitor::Mode peer_mode = monitor::Mode::kSync;  // latest sender mode received
  VecX peer_X;                                     // latest sender tip received
  bool have_peer_X = false;
};

monitor::Mode safe_mode(const monitor::Supervisor& s) { return s.mode(); }

}  // namespace

struct SimMonitoring::Impl {
  MonitoringSpec spec;
  double dt;
  const model::Model *ctrl_l, *ctrl_f, *mass_l, *mass_f;
  model::Data data_ml, data_mf, data_cl, data_cf;
  VecQ K_l, K_f;
  bool truth;
  double xi = 0.0;
  Direction l2f, f2l;  // l2f: T_r (leader -> follower), f2l: T_s
  std::unique_ptr<monitor::NodeMonitor> mon_l, mon_f;
  std::unique_ptr<monitor::Supervisor> sup_l, sup_f;
  std::unique_ptr<monitor::LambdaScheduler> sched;
  monitor::PassivityPort pass_l, pass_f;
  monitor::RtsbtParams params;
  double lambda_now, lambda_dot_now = 0.0;
  VecQ tau_prev_l, tau_prev_f;
  bool have_prev = false;
  MonitorRecord rec;
  // V_2 bound integration (follower's view).
  bool anchored = false;
  double bound_t = 0.0, bound_g = 0.0;
  double sched_min_lambda = 0.0;
  double passivity_dissipated_extra = 0.0;
  // Follower hold by reference (follower_reference): the supervisor's last ramp and the held point.
  double ramp_f = 0.0;
  double ramp_l = 0.0;  // the leader's coupling ramp (supervised): 1 = fully coupled
  bool holding = false;
  VecX held_X;
  control::StateMsg ref_out, ref_out_l;

  void on_terms(Direction& d, monitor::NodeMonitor& rx, monitor::NodeMonitor& tx, double now, bool rx_is_follower) {
    while (auto r = d.terms->pop(to_ns(now) + 1000)) {
      const double delay = static_cast<double>(r->release_ns - r->send_ns) * 1e-9;
      const bool late = delay > d.tbar + 1e-9;
      // Stamps are whole nanoseconds: 1 ns of uncertainty keeps a delay equal to Tbar_i a "holds".
      rx.on_peer_delay(delay, 1e-9, late);
      tx.on_reported_own_delay(delay, 1e-9);
      d.last_arrival_s = now;
      d.peak_delay_s = std::max(d.peak_delay_s, delay);
      d.e_in_peer = r->sample.e_in;
      d.peer_mode = r->sample.mode;
      d.peer_X = r->sample.X;
      d.have_peer_X = true;
      // The storage argument is that of the coupled loop: while a supervisor ramps the coupling
      // in (after sync or a hold) the reference and the torque are not the law's, so the
      // checks skip those samples, as they skip a moving lambda.
      const bool coupled = !spec.supervise || (ramp_l >= 1.0 && ramp_f >= 1.0);
      const bool settled = !sched || sched->state().settled;
      const bool valid = settled && coupled;
      const monitor::CheckGate gate = !coupled   ? monitor::CheckGate::kUncoupled
                                      : !settled ? monitor::CheckGate::kLambdaMoving
                                                 : monitor::CheckGate::kChecked;
      const auto a =
          rx.on_peer_sample(r->sample.stamp_s, r->sample.X, monitor::LocalTerms::unpack(r->sample.terms), gate);
      if (rx_is_follower && a.status == monitor::AssembleStatus::kOk) {
        const auto& v = a.value;
        const double g = params.xi - v.zqz + v.unmodelled;
        if (!anchored || !valid || v.t - bound_t > spec.settings.dissipation.max_gap_s) {
          rec.v2_bound = v.v2;
          anchored = true;
        } else {
          rec.v2_bound += 0.5 * (g + bound_g) * (v.t - bound_t);
        }
        bound_t = v.t;
        bound_g = g;
      }
    }
  }
};

SimMonitoring::SimMonitoring(const MonitoringSpec& spec, const Scenario& sc, const model::Model& ctrl_leader,
                             const model::Model& ctrl_follower, const model::Model& mass_leader,
                             const model::Model& mass_follower, bool truth_models, double dt,
                             const control::StateMsg& init_leader, const control::StateMsg& init_follower)
    : p_(std::make_unique<Impl>()) {
  Impl& m = *p_;
  m.spec = spec;
  m.dt = dt;
  m.ctrl_l = &ctrl_leader;
  m.ctrl_f = &ctrl_follower;
  m.mass_l = &mass_leader;
  m.mass_f = &mass_follower;
  m.data_ml = mass_leader.make_data();
  m.data_mf = mass_follower.make_data();
  m.data_cl = ctrl_leader.make_data();
  m.data_cf = ctrl_follower.make_data();
  m.truth = truth_models && spec.settings.model_is_truth;
  const control::LawParams& lp = sc.leader->law;
  const control::LawParams& fp = sc.follower.law;
  m.K_l = lp.K;
  m.K_f = fp.K;

  m.params = monitor_params(sc, ctrl_leader.task_dim());
  const monitor::RtsbtParams& P = m.params;
  m.xi = P.xi;
  m.lambda_now = P.lambda;
  m.sched_min_lambda = P.lambda;

  // Links: the scenario's delays are the bounds Tbar_i; a link profile gives what the network does.
  delay::LinkProfile prof_r, prof_s;
  prof_r.delay_s = P.tbar_r;
  prof_s.delay_s = P.tbar_s;
  prof_r.seed = 1;
  prof_s.seed = 2;
  if (spec.link) {
    prof_r = spec.link->leader_to_follower;
    prof_s = spec.link->follower_to_leader;
  }
  auto max_delay = [](const delay::LinkProfile& p) {
    double j =
        p.jitter.clip_s > 0 ? p.jitter.clip_s : std::max({p.jitter.max_s, 6 * p.jitter.sigma_s, 20 * p.jitter.scale_s});
    double tr = 0.0;
    for (double d : p.trace.delay_s) tr = std::max(tr, d);
    return std::max(p.delay_s + j, tr) + p.duplicate_gap_s;
  };
  const double md = std::max({max_delay(prof_r), max_delay(prof_s), P.tbar_r, P.tbar_s});
  const auto cap = static_cast<std::size_t>(std::ceil((md + 0.5) / dt)) * 2 + 64;
  auto setup = [&](Direction& d, const delay::LinkProfile& prof, double tbar, const control::StateMsg& init) {
    d.tbar = tbar;
    d.terms = std::make_unique<delay::DelayLine<TermsPacket>>(prof, cap);
    d.newest = d.out = init;
    if (spec.link) d.state = std::make_unique<delay::DelayLine<control::StateMsg>>(prof, cap);
    if (spec.link && spec.playout) {
      delay::PlayoutConfig pc = *spec.playout;
      pc.delay_s = tbar;  // constant Tbar_i: the bound the monitors and the theorem use
      pc.period_s = dt;
      pc.capacity = std::max(pc.capacity, cap);
      d.playout = std::make_unique<delay::PlayoutBuffer<control::StateMsg, StateLerp>>(pc, StateLerp{});
    }
  };
  setup(m.l2f, prof_r, P.tbar_r, init_leader);
  setup(m.f2l, prof_s, P.tbar_s, init_follower);

  monitor::NodeMonitorConfig mc;
  mc.params = P;
  mc.period_s = dt;
  mc.max_delay_s = std::max(md, P.tbar()) + 0.1;
  mc.dissipation = spec.settings.dissipation;
  mc.dissipation.period_s = dt;
  mc.bound = bound_config(spec.settings, P);
  mc.late_window = spec.settings.late_window;
  mc.chatter = spec.settings.chatter;
  mc.frozen = spec.settings.frozen;
  mc.law_covered = storage_checks_cover(sc);
  mc.model_is_truth = m.truth;
  mc.inertia_uncertainty_r =
      inertia_uncertainty(sc.leader->law, ctrl_leader, m.truth, spec.settings.inertia_uncertainty_r);
  mc.inertia_uncertainty_s =
      inertia_uncertainty(sc.follower.law, ctrl_follower, m.truth, spec.settings.inertia_uncertainty_s);
  mc.side = monitor::Side::kLeader;
  mc.sampled_gain_k = sampled_gain_k(sc.leader->law);
  m.mon_l = std::make_unique<monitor::NodeMonitor>(mc);
  mc.side = monitor::Side::kFollower;
  mc.sampled_gain_k = sampled_gain_k(sc.follower.law);
  m.mon_f = std::make_unique<monitor::NodeMonitor>(mc);
  monitor::SupervisorConfig scfg = spec.settings.supervisor;
  scfg.role = monitor::Role::kLeader;
  m.sup_l = std::make_unique<monitor::Supervisor>(scfg);
  scfg.role = monitor::Role::kFollower;
  m.sup_f = std::make_unique<monitor::Supervisor>(scfg);
  if (spec.supervise && spec.settings.lambda_scheduler_enabled) {
    monitor::LambdaSchedulerConfig lc = spec.settings.lambda_scheduler;
    lc.lambda_nominal = P.lambda;
    m.sched = std::make_unique<monitor::LambdaScheduler>(lc);
  }
  // The passivity controller acts only when enabled and supervising; otherwise it observes.
  monitor::PassivityConfig pcfg = spec.settings.passivity;
  pcfg.control = pcfg.control && spec.settings.passivity_enabled && spec.supervise;
  m.pass_l = monitor::PassivityPort(pcfg);
  m.pass_f = monitor::PassivityPort(pcfg);
  m.rec.present = true;
  m.rec.lambda = P.lambda;
}

SimMonitoring::~SimMonitoring() = default;

bool SimMonitoring::owns_state_links() const noexcept { return static_cast<bool>(p_->l2f.state); }

void SimMonitoring::send_state(bool from_leader, const control::StateMsg& msg) noexcept {
  Direction& d = from_leader ? p_->l2f : p_->f2l;
  if (d.state) (void)d.state->push(to_ns(msg.stamp_s), msg);
}

const control::StateMsg& SimMonitoring::follower_reference(const control::StateMsg& remote,
                                                           const VecX& own_X) noexcept {
  Impl& m = *p_;
  // The blend follows the ramp alone: on re-entering run the supervisor stops holding at once
  // but its ramp starts from 0, so the reference must go on from the held point (returning the
  // remote reference there stepped it by the whole leader-follower distance: 2.2 m and a 5 m/s
  // whip on lambda 20 after a hold, measured by teleop_monitor_eval).
  if (!m.spec.supervise || m.ramp_f >= 1.0) {
    m.holding = false;
    return remote;
  }
  if (!m.holding) {  // hold where the follower is now: no step in the reference
    m.held_X = own_X;
    m.holding = true;
  }
  m.ref_out = remote;
  m.ref_out.X = m.ramp_f * remote.X + (1.0 - m.ramp_f) * m.held_X;
  // Not d/dt of the blend: its ramp_dot (X_r - X_held) term is 10 m/s per metre apart while the
  // coupling ramps out in 0.1 s, and made supervised runs whip (measured); the blend's velocity
  // reference is the remote one, scaled.
  m.ref_out.Xdot = m.ramp_f * remote.Xdot;
  return m.ref_out;
}

const control::StateMsg& SimMonitoring::leader_reference(const control::StateMsg& remote, const VecX& own_X,
                                                         const VecX& own_Xdot) noexcept {
  Impl& m = *p_;
  if (!m.spec.supervise || m.ramp_l >= 1.0) return remote;
  m.ref_out_l = remote;
  m.ref_out_l.X = m.ramp_l * remote.X + (1.0 - m.ramp_l) * own_X;
  m.ref_out_l.Xdot = m.ramp_l * remote.Xdot + (1.0 - m.ramp_l) * own_Xdot;
  return m.ref_out_l;
}

const control::StateMsg& SimMonitoring::receive_state(bool at_leader, double t) noexcept {
  Direction& d = at_leader ? p_->f2l : p_->l2f;
  if (!d.state) return d.out;
  const std::int64_t now = to_ns(t);
  while (auto r = d.state->pop(now + 1000)) {
    if (d.playout) {
      (void)d.playout->push(r->send_ns, r->release_ns, r->sample);
    } else if (r->sample.stamp_s >= d.newest.stamp_s) {
      d.newest = r->sample;
    }
  }
  if (d.playout) {
    control::StateMsg o = d.out;
    if (d.playout->output(now, o).status != delay::PlayoutStatus::kEmpty) d.out = o;
  } else {
    d.out = d.newest;
  }
  return d.out;
}

double SimMonitoring::lambda() const noexcept { return p_->lambda_now; }
double SimMonitoring::lambda_dot() const noexcept { return p_->lambda_dot_now; }

const MonitorRecord& SimMonitoring::after_laws(double t, const SideTick& L, const SideTick& F, VecQ& tau_l,
                                               VecQ& tau_f) noexcept {
  Impl& m = *p_;
  const control::LawOutput& ol = *L.law;
  const control::LawOutput& of = *F.law;

  // Supervisors decide from what the monitors knew at the end of the last tick.
  const bool nf_l = !tau_l.allFinite() || !L.q.allFinite() || !L.qdot.allFinite();
  const bool nf_f = !tau_f.allFinite() || !F.q.allFinite() || !F.qdot.allFinite();
  const double to = m.spec.peer_timeout_s;
  const bool alive_at_l = m.f2l.last_arrival_s >= 0 && t - m.f2l.last_arrival_s <= to;
  const bool alive_at_f = m.l2f.last_arrival_s >= 0 && t - m.l2f.last_arrival_s <= to;
  const auto& sl = m.sup_l->step(t, m.dt, m.mon_l->supervisor_inputs(alive_at_l, true, nf_l));
  monitor::SupervisorInputs in_f = m.mon_f->supervisor_inputs(alive_at_f, true, nf_f);
  monitor::set_peer_inputs(in_f, m.l2f.peer_mode, m.l2f.have_peer_X, of.X, m.l2f.peer_X);
  const auto& sf = m.sup_f->step(t, m.dt, in_f);

  // Passivity observer/controller on both ports: f = -taubar (force of the channel on the robot).
  VecX f_out;
  const auto pr_l = m.pass_l.step(m.dt, -ol.taubar, ol.Xdot, m.f2l.e_in_peer, f_out);
  VecX f_out_f;
  const auto pr_f = m.pass_f.step(m.dt, -of.taubar, of.Xdot, m.l2f.e_in_peer, f_out_f);

  if (m.spec.supervise) {
    // Follower: held by its reference (follower_reference, next tick), not by a torque. The
    // nominal hold torque K^0 q + G^0 that was used here is unstable whenever k^0 > k: the excess
    // stiffness compensation pushes q further (measured: theta wound up 1.3 -> 999 rad in 16 s).
    m.ramp_f = sf.ramp;
    m.ramp_l = sl.ramp;
    // Leader: the coupling ramps through its reference (leader_reference, next tick), as in the
    // nodes; here only the extra damping -d Xdot in task space (core/monitor/supervisor_actions.hpp).
    // Ramping the whole torque instead ramped out the gravity compensation too: a held leader
    // sagged 2.9 m from its follower, and the re-coupled follower whipped (teleop_monitor_eval,
    // Gilbert-Elliott bursts).
    monitor::apply_leader_coupling(*m.ctrl_l, m.data_cl, 1.0, sl.leader_damping, L.q, L.qdot, ol.Xdot, tau_l);
    {
      if (pr_l.active) {
        m.ctrl_l->compute_kinematics(m.data_cl, L.q, L.qdot);
        tau_l.noalias() += m.data_cl.J.transpose() * (f_out - (-ol.taubar));
      }
      if (pr_f.active) {
        m.ctrl_f->compute_kinematics(m.data_cf, F.q, F.qdot);
        tau_f.noalias() += m.data_cf.J.transpose() * (f_out_f - (-of.taubar));
      }
    }
    // Lambda: one value for both sides (they must agree; the nodes would negotiate it).
    if (m.sched) {
      const double req = std::max(m.params.tbar_s, m.f2l.peak_delay_s) + std::max(m.params.tbar_r, m.l2f.peak_delay_s);
      const auto& ls = m.sched->step(m.dt, req, std::min(sl.lambda_factor, sf.lambda_factor));
      if (ls.lambda != m.lambda_now) {
        monitor::RtsbtParams p = m.params;
        p.lambda = ls.lambda;
        m.mon_l->set_params(p);
        m.mon_f->set_params(p);
      }
      m.lambda_now = ls.lambda;
      m.lambda_dot_now = ls.lambda_dot;
      m.sched_min_lambda = std::min(m.sched_min_lambda, ls.lambda);
    }
  }
  // Fault: no actuator command at all (supervisor.hpp, actuators_off), after every other action.
  if (m.spec.supervise) {
    if (sl.actuators_off) tau_l.setZero();
    if (sf.actuators_off) tau_f.setZero();
  }
  // The peaks decay slowly: a delay spike keeps lambda down for a while (about 1 s per 0.1 s of excess).
  for (Direction* d : {&m.l2f, &m.f2l}) d->peak_delay_s = std::max(0.0, d->peak_delay_s - 0.1 * m.dt);

  // Local storage terms from the applied torques (the unmodelled power covers what the
  // supervisor changed, too: its difference to tau_raw enters the limiter term).
  auto unmodelled = [&](const control::LawOutput& o, const VecQ& tau, const VecQ& prev) {
    if (!m.spec.supervise) return o.unmodelled_power;
    return monitor::applied_unmodelled_power(o.s, tau, o.tau_raw, m.have_prev ? &prev : nullptr);
  };
  const double u_l = unmodelled(ol, tau_l, m.tau_prev_l);
  const double u_f = unmodelled(of, tau_f, m.tau_prev_f);
  m.mass_l->compute_dynamics(m.data_ml, L.q, L.qdot);
  m.mass_f->compute_dynamics(m.data_mf, F.q, F.qdot);
  MatQ KB_l = m.K_l.asDiagonal();
  MatQ KB_f = m.K_f.asDiagonal();
  KB_f += m.data_mf.B;
  const auto& terms_l = m.mon_l->local_step(
      t, ol.X,
      monitor::SideSignals{ol.s, m.data_ml.M, KB_l, ol.e, ol.edot, ol.Xdot, ol.Js, L.force_in, u_l, &tau_l, &L.q});
  const auto& terms_f = m.mon_f->local_step(
      t, of.X,
      monitor::SideSignals{of.s, m.data_mf.M, KB_f, of.e, of.edot, of.Xdot, of.Js, F.force_in, u_f, &tau_f, &F.q});
  TermsPacket pk;
  pk.stamp_s = t;
  pk.X = ol.X;
  pk.terms = terms_l.pack();
  pk.e_in = m.pass_l.e_in();
  pk.mode = sl.mode;
  (void)m.l2f.terms->push(to_ns(t), pk);
  pk.X = of.X;
  pk.terms = terms_f.pack();
  pk.e_in = m.pass_f.e_in();
  pk.mode = sf.mode;
  (void)m.f2l.terms->push(to_ns(t), pk);
  m.tau_prev_l = tau_l;
  m.tau_prev_f = tau_f;
  m.have_prev = true;

  // Peer terms that arrived by now (the same delays as the state).
  m.on_terms(m.l2f, *m.mon_f, *m.mon_l, t, true);
  m.on_terms(m.f2l, *m.mon_l, *m.mon_f, t, false);

  const auto& a = m.mon_f->last_assembled();
  m.rec.v1 = a.v1;
  m.rec.v2 = a.v2;
  m.rec.v1_bound = m.rec.v2_bound + (a.v1 - a.v2);
  m.rec.z_norm = a.z_norm;
  m.rec.radius = m.mon_f->report().storage[4];
  m.rec.lambda = m.lambda_now;
  m.rec.mode_r = static_cast<int>(safe_mode(*m.sup_l));
  m.rec.mode_s = static_cast<int>(safe_mode(*m.sup_f));
  m.rec.passivity_w_s = pr_f.w;
  return m.rec;
}

nlohmann::json SimMonitoring::summary() const {
  const Impl& m = *p_;
  using nlohmann::json;
  const auto sl = m.mon_l->summary();
  const auto sf = m.mon_f->summary();
  const bool with_forces = bound_config(m.spec.settings, m.params).with_forces;
  auto side = [with_forces](const monitor::MonitorSummary& s) {
    return json{{"v1_max", s.v1_max},
                {"assembled", s.assembled},
                {"dissipation_violations", s.dissipation_violations},
                {"dissipation_windows", s.dissipation_windows},
                {"dissipation_windows_violated", s.dissipation_windows_violated},
                {"dissipation_worst_ratio", s.dissipation_worst_ratio},
                {"bound_violations", s.bound_violations},
                {"bound_radius", std::isfinite(s.bound_radius) ? json(s.bound_radius) : json(nullptr)},
                {"bound_max_ratio", s.bound_max_ratio},
                {"precondition_violations", s.precondition_violations},
                {"late_samples", s.late_samples},
                {"history_truncated", s.history_truncated},
                {"checks", monitor_checks_json(s, with_forces)}};
  };
  json changes = json::array();
  auto add_log = [&](const monitor::Supervisor& s, const char* name) {
    for (std::size_t i = 0; i < s.log_size(); ++i) {
      const auto& tr = s.log(i);
      changes.push_back({{"t_s", tr.t},
                         {"side", name},
                         {"from", std::string(monitor::to_string(tr.from))},
                         {"to", std::string(monitor::to_string(tr.to))},
                         {"cause", std::string(monitor::to_string(tr.cause))}});
    }
  };
  add_log(*m.sup_l, "leader");
  add_log(*m.sup_f, "follower");
  std::stable_sort(changes.begin(), changes.end(),
                   [](const json& a, const json& b) { return a["t_s"].get<double>() < b["t_s"].get<double>(); });
  auto link_json = [](const Direction& d) {
    const auto& c = d.terms->counters();
    json j{{"sent", c.sent},
           {"delivered", c.delivered},
           {"lost", c.lost},
           {"tbar_s", d.tbar},
           {"delay_max_s", d.terms->delay_histogram().count() ? d.terms->delay_histogram().max() : 0.0}};
    if (d.playout) {
      const auto& pc = d.playout->counters();
      j["playout"] = {{"late", pc.late}, {"fresh", pc.fresh}, {"held", pc.held}, {"extrapolated", pc.extrapolated}};
    }
    return j;
  };
  json j{{"model", m.truth ? "truth" : "nominal"},
         {"v1_max", std::max(sl.v1_max, sf.v1_max)},
         {"dissipation_violations", sl.dissipation_violations + sf.dissipation_violations},
         {"bound_violations", sl.bound_violations + sf.bound_violations},
         {"precondition_violations", sl.precondition_violations + sf.precondition_violations},
         {"late_samples", sl.late_samples + sf.late_samples},
         {"mode_changes", changes},
         {"supervised", m.spec.supervise},
         {"xi", m.xi},
         {"lambda_min_applied", m.sched_min_lambda},
         {"final_mode",
          {{"leader", std::string(monitor::to_string(m.sup_l->mode()))},
           {"follower", std::string(monitor::to_string(m.sup_f->mode()))}}},
         {"passivity",
          {{"min_observed_w_leader", std::isfinite(m.pass_l.min_observed()) ? m.pass_l.min_observed() : 0.0},
           {"min_observed_w_follower", std::isfinite(m.pass_f.min_observed()) ? m.pass_f.min_observed() : 0.0},
           {"dissipated_J", m.pass_l.dissipated() + m.pass_f.dissipated()},
           {"active_steps", m.pass_l.active_steps() + m.pass_f.active_steps()}}},
         {"leader", side(sl)},
         {"follower", side(sf)},
         {"links", {{"leader_to_follower", link_json(m.l2f)}, {"follower_to_leader", link_json(m.f2l)}}}};
  return j;
}

}  // namespace teleop::sim
