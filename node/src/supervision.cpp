// NodeSupervision: core/monitor's NodeMonitor + Supervisor (+ LambdaScheduler) for one node.
#include "teleop/node/supervision.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "teleop/monitor/supervisor_actions.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/monitoring.hpp"

namespace teleop::node {

using model::MatQ;
using model::VecQ;
using model::VecX;

struct NodeSupervision::Impl {
  bool leader = false;
  double dt = 1e-3;
  const model::Model* ctrl = nullptr;
  std::unique_ptr<model::Model> nominal;  // the controller model with Theta^0: M for s^T M s
  model::Data d_ctrl, d_nom;
  VecQ K;
  monitor::RtsbtParams params;
  monitor::SupervisorConfig sup_cfg;
  double max_gap_s = 0.01;
  bool bound_with_forces = false;
  std::optional<monitor::NodeMonitor> mon;
  std::optional<monitor::Supervisor> sup;
  std::optional<monitor::LambdaScheduler> sched;
  double tbar_in = 0.0, tbar_out = 0.0;
  double peak_in_s = 0.0;       // decaying peak of the inbound delays (scheduler input)
  double peer_factor = 1.0;     // the peer supervisor's lambda factor (from its report's mode)
  double peer_peak_in_s = 0.0;  // the peer's measured inbound peak = our outbound direction (its report)
  double lambda_now = 0.0, lambda_dot_now = 0.0, lambda_min_applied = 0.0;
  bool ever_coupled = false;
  // Last tick at which the applied torque was not the full RTSBT law (ramp < 1): windows up to
  // then are outside the theorem's closed loop and not checked.
  double last_uncoupled_t = 1e300;
  VecQ tau_prev;
  bool have_prev = false;
  std::array<double, kTerms> terms{};
  // Passivity observer/controller on this side's channel port (as teleop_sim): f = -taubar.
  monitor::PassivityPort pass;
  bool pass_control = false;
  double e_in_peer = 0.0;  // the peer's E_in as last received (it carries its own delay)
  VecX f_pass;             // f after the controller (sized once)
  // V_2 bound integration for the log (as teleop_sim: from the last restart of the history).
  bool anchored = false;
  double bound_t = 0.0, bound_g = 0.0;
};

NodeSupervision::NodeSupervision(const sim::Scenario& sc, bool leader, const model::Model& ctrl, double dt,
                                 const SupervisionOptions& opt)
    : p_(std::make_unique<Impl>()), opt_(opt) {
  if (!sc.leader) throw std::invalid_argument("node supervision needs a teleoperation scenario (leader section)");
  Impl& m = *p_;
  const control::LawParams& law = leader ? sc.leader->law : sc.follower.law;
  m.leader = leader;
  m.dt = dt;
  m.ctrl = &ctrl;
  m.nominal = ctrl.with_params(law.theta0);
  m.d_ctrl = ctrl.make_data();
  m.d_nom = m.nominal->make_data();
  m.K = law.K;
  m.params = sim::monitor_params(sc, ctrl.task_dim());
  m.tbar_in = leader ? m.params.tbar_s : m.params.tbar_r;
  m.tbar_out = leader ? m.params.tbar_r : m.params.tbar_s;
  const monitor::MonitorSettings& ms = sc.monitoring.settings;
  m.max_gap_s = ms.dissipation.max_gap_s;

  monitor::NodeMonitorConfig mc;
  mc.side = leader ? monitor::Side::kLeader : monitor::Side::kFollower;
  mc.params = m.params;
  mc.period_s = dt;
  // The assembler looks up this side's terms at the peer's stamp: as old as the inbound delay.
  mc.max_delay_s = std::max(m.params.tbar(), std::max(m.params.tbar_r, m.params.tbar_s) + 0.5) + 0.1;
  mc.dissipation = ms.dissipation;
  mc.dissipation.period_s = dt;
  // As teleop_sim: Cor. 4.1.2's bound whenever the operator's force is bounded, unless the
  // scenario says otherwise (a node's leader is always pushed by someone, docs/nodes.md).
  mc.bound = sim::bound_config(ms, m.params);
  m.bound_with_forces = mc.bound.with_forces;
  mc.late_window = ms.late_window;
  mc.chatter = ms.chatter;
  mc.frozen = ms.frozen;
  mc.sampled_gain_k = sim::sampled_gain_k(law);
  mc.law_covered = sim::storage_checks_cover(sc);
  mc.model_is_truth = false;
  // The storage's M is Theta^0's: allow for its error on both sides (as teleop_sim with model:
  // nominal). The peer's inertial entries come from its own model (start-up only).
  {
    const auto peer_model = sim::make_model(leader ? sc.follower.model : sc.leader->model, "peer model");
    const model::Model& lm = leader ? ctrl : *peer_model;
    const model::Model& fm = leader ? *peer_model : ctrl;
    mc.inertia_uncertainty_r = sim::inertia_uncertainty(sc.leader->law, lm, false, ms.inertia_uncertainty_r);
    mc.inertia_uncertainty_s = sim::inertia_uncertainty(sc.follower.law, fm, false, ms.inertia_uncertainty_s);
  }
  m.mon.emplace(mc);
  m.sup_cfg = ms.supervisor;
  m.sup_cfg.role = leader ? monitor::Role::kLeader : monitor::Role::kFollower;
  m.sup.emplace(m.sup_cfg);
  if (opt.apply && ms.lambda_scheduler_enabled) {
    monitor::LambdaSchedulerConfig lc = ms.lambda_scheduler;
    lc.lambda_nominal = m.params.lambda;
    m.sched.emplace(lc);
  }
  // The controller acts only when enabled and supervising; otherwise it observes.
  monitor::PassivityConfig pcfg = ms.passivity;
  pcfg.control = pcfg.control && ms.passivity_enabled && opt.apply;
  m.pass = monitor::PassivityPort(pcfg);
  m.pass_control = pcfg.control;
  m.f_pass = VecX::Zero(ctrl.task_dim());
  m.lambda_now = m.lambda_min_applied = m.params.lambda;
  m.tau_prev = VecQ::Zero(ctrl.dof());
  rec_.present = true;
  rec_.lambda = m.params.lambda;
}

NodeSupervision::~NodeSupervision() = default;

double NodeSupervision::lambda() const noexcept { return p_->lambda_now; }
double NodeSupervision::lambda_dot() const noexcept { return p_->lambda_dot_now; }
monitor::Mode NodeSupervision::mode() const noexcept { return p_->sup->mode(); }
const monitor::SupervisorOutputs& NodeSupervision::outputs() const noexcept { return p_->sup->outputs(); }

bool NodeSupervision::coupling_allowed() const noexcept {
  if (!opt_.apply) return true;
  const monitor::Mode md = p_->sup->mode();
  if (md == monitor::Mode::kRun || md == monitor::Mode::kDegraded) return true;
  return md == monitor::Mode::kSync && !p_->ever_coupled;
}

void NodeSupervision::on_peer_delay(double delay_s) noexcept {
  Impl& m = *p_;
  const double unc = opt_.delay_uncertainty_s;
  const bool late = delay_s > m.tbar_in + unc;
  m.mon->on_peer_delay(delay_s, unc, late);
  m.peak_in_s = std::max(m.peak_in_s, delay_s);
}

bool NodeSupervision::on_peer_state(double t_stamp_s, const VecX& X,
                                    const std::array<double, transport::kStorageTermsMax>& storage,
                                    std::uint8_t count) noexcept {
  Impl& m = *p_;
  if (count < kTerms) return false;  // a peer without monitors: delays only
  std::array<double, kTerms> packed{};
  std::copy_n(storage.begin(), kTerms, packed.begin());
  // The theorem covers the full law at constant lambda: not while lambda moves or the ramp blends.
  const bool coupled = t_stamp_s > m.last_uncoupled_t;
  const bool settled = !m.sched || m.sched->state().settled;
  const bool valid = settled && coupled;
  const monitor::CheckGate gate = !coupled   ? monitor::CheckGate::kUncoupled
                                  : !settled ? monitor::CheckGate::kLambdaMoving
                                             : monitor::CheckGate::kChecked;
  const auto a = m.mon->on_peer_sample(t_stamp_s, X, monitor::LocalTerms::unpack(packed), gate);
  if (a.status != monitor::AssembleStatus::kOk) return false;
  const auto& v = a.value;
  const double g = m.params.xi - v.zqz + v.unmodelled;
  if (!m.anchored || !valid || v.t - m.bound_t > m.max_gap_s) {
    rec_.v2_bound = v.v2;
    m.anchored = true;
  } else {
    rec_.v2_bound += 0.5 * (g + m.bound_g) * (v.t - m.bound_t);
  }
  m.bound_t = v.t;
  m.bound_g = g;
  rec_.v1 = v.v1;
  rec_.v2 = v.v2;
  rec_.v1_bound = rec_.v2_bound + (v.v1 - v.v2);
  rec_.z_norm = v.z_norm;
  rec_.radius = m.mon->report().storage[4];
  return true;
}

void NodeSupervision::on_peer_energy(double e_in_peer) noexcept { p_->e_in_peer = e_in_peer; }

void NodeSupervision::on_reference_switched() noexcept { p_->mon->reference_switched(); }

double NodeSupervision::energy_in() const noexcept { return p_->pass.e_in(); }

void NodeSupervision::on_peer_report(const transport::MonitorReport& r) noexcept {
  peer_mode_ = r.mode;
  p_->peer_peak_in_s = r.inbound_delay_peak_s;
  p_->peer_factor =
      r.mode == static_cast<std::uint8_t>(monitor::Mode::kDegraded) ? p_->sup_cfg.degrade_lambda_factor : 1.0;
}

const std::array<double, NodeSupervision::kTerms>& NodeSupervision::after_law(double t, const control::LawOutput& law,
                                                                              const VecQ& q, const VecQ& qdot,
                                                                              double qdot_noise, const VecX& force_in,
                                                                              const PeerStatus& peer,
                                                                              VecQ& tau) noexcept {
  Impl& m = *p_;
  const bool nf = !tau.allFinite() || !q.allFinite() || !qdot.allFinite();
  monitor::SupervisorInputs in = m.mon->supervisor_inputs(peer.alive, peer.synced, nf);
  // The leader's mode as its last MonitorReport said (none yet: sync), and the gap to its tip.
  const auto pm = peer_mode_ < 0 ? monitor::Mode::kSync : static_cast<monitor::Mode>(peer_mode_);
  monitor::set_peer_inputs(in, pm, peer.X != nullptr, law.X, peer.X ? *peer.X : law.X);
  if (opt_.apply && !coupling_allowed()) {
    // Uncoupled (hold, sync after a hold) the checks of the coupled loop say nothing (||z|| holds
    // the distance to a leader moving freely); stale results must not block the recovery.
    in.dissipation_violation = in.bound_violation = false;
  }
  const monitor::SupervisorOutputs& so = m.sup->step(t, m.dt, in);
  if (so.mode == monitor::Mode::kRun || so.mode == monitor::Mode::kDegraded) m.ever_coupled = true;
  if (!opt_.apply)
    m.last_uncoupled_t = -1e300;
  else if (so.ramp < 1.0)
    m.last_uncoupled_t = t;
  if (opt_.apply) {
    // Hold and re-coupling act through the gate's reference (coupling_allowed): the follower's
    // law regulates to its hold point, the leader's reference follows its own tip (gravity
    // compensation stays). Not teleop_sim's former torque blends: the leader's ramp * tau also
    // ramps out gravity compensation (the arm sagged and the coupled follower diverged), and the
    // nominal hold torque K^0 q + G^0 winds theta up whenever k^0 > k (docs/nodes.md).
    if (m.leader) monitor::apply_leader_coupling(*m.ctrl, m.d_ctrl, 1.0, so.leader_damping, q, qdot, law.Xdot, tau);
  }
  {
    // Channel port: f = -taubar (the force of the channel on this robot), v = Xdot. When the
    // energy leaving here would exceed what entered at the peer, the controller damps the deficit.
    const VecX f = -law.taubar;
    const monitor::PassivityResult pr = m.pass.step(m.dt, f, law.Xdot, m.e_in_peer, m.f_pass);
    rec_.passivity_w_s = pr.w;
    if (pr.active) {
      m.ctrl->compute_kinematics(m.d_ctrl, q, qdot);
      tau.noalias() += m.d_ctrl.J.transpose() * (m.f_pass - f);
    }
  }
  if (opt_.apply) {
    if (m.sched) {
      // Inbound: our measured peak; outbound: the peer's (from its report; the bound before one).
      // Both nodes then schedule on the same Tbar and the same factors, so their lambdas agree
      // up to the report period and the link delay.
      const double req = std::max(m.tbar_in, m.peak_in_s) + std::max(m.tbar_out, m.peer_peak_in_s);
      const auto& ls = m.sched->step(m.dt, req, std::min(so.lambda_factor, m.peer_factor));
      if (ls.lambda != m.lambda_now) {
        monitor::RtsbtParams p = m.params;
        p.lambda = ls.lambda;
        m.mon->set_params(p);
      }
      m.lambda_now = ls.lambda;
      m.lambda_dot_now = ls.lambda_dot;
      m.lambda_min_applied = std::min(m.lambda_min_applied, ls.lambda);
    }
  }
  // Fault: no actuator command at all (supervisor.hpp, actuators_off), after every other action.
  if (opt_.apply && so.actuators_off) tau.setZero();
  m.peak_in_s = std::max(0.0, m.peak_in_s - 0.1 * m.dt);  // about 1 s per 0.1 s of excess, as teleop_sim

  const double u = opt_.apply
                       ? monitor::applied_unmodelled_power(law.s, tau, law.tau_raw, m.have_prev ? &m.tau_prev : nullptr)
                       : law.unmodelled_power;
  m.nominal->compute_dynamics(m.d_nom, q, qdot);
  // The s-block of Q is K_i alone: B >= 0, and the nominal beta (3x the true one on 4.5) would
  // overstate the dissipation the plant provides.
  const MatQ KB = m.K.asDiagonal();
  const monitor::LocalTerms& lt = m.mon->local_step(
      t, law.X,
      monitor::SideSignals{law.s, m.d_nom.M, KB, law.e, law.edot, law.Xdot, law.Js, force_in, u, &tau, &q, qdot_noise});
  m.terms = lt.pack();
  m.tau_prev = tau;
  m.have_prev = true;
  rec_.lambda = m.lambda_now;
  const int own = static_cast<int>(so.mode);
  (m.leader ? rec_.mode_r : rec_.mode_s) = own;
  (m.leader ? rec_.mode_s : rec_.mode_r) = peer_mode_ < 0 ? 0 : peer_mode_;
  return m.terms;
}

void NodeSupervision::fill_report(transport::MonitorReport& r) const noexcept {
  const Impl& m = *p_;
  const monitor::MonitorReportValues v = m.mon->report();
  r.mode = static_cast<std::uint8_t>(m.sup->mode());
  r.storage = v.storage;
  r.storage_count = static_cast<std::uint8_t>(v.storage.size());
  r.violation_flags = v.violation_flags;
  r.violation_count = v.violation_count;
  r.transition_count = static_cast<std::uint32_t>(m.sup->transitions());
  r.last_transition_cause = m.sup->log_size() ? static_cast<std::uint8_t>(m.sup->log(m.sup->log_size() - 1).cause) : 0;
  r.inbound_delay_peak_s = m.peak_in_s;
}

nlohmann::json NodeSupervision::summary(const char* side_name) const {
  using nlohmann::json;
  const Impl& m = *p_;
  const monitor::MonitorSummary s = m.mon->summary();
  json changes = json::array();
  for (std::size_t i = 0; i < m.sup->log_size(); ++i) {
    const auto& tr = m.sup->log(i);
    changes.push_back({{"t_s", tr.t},
                       {"side", side_name},
                       {"from", std::string(monitor::to_string(tr.from))},
                       {"to", std::string(monitor::to_string(tr.to))},
                       {"cause", std::string(monitor::to_string(tr.cause))}});
  }
  auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return json{
      {"model", "nominal"},
      {"v1_max", s.v1_max},
      {"dissipation_violations", s.dissipation_violations},
      {"bound_violations", s.bound_violations},
      {"precondition_violations", s.precondition_violations},
      {"late_samples", s.late_samples},
      {"mode_changes", changes},
      {"mode_changes_total", m.sup->transitions()},
      {"supervised", opt_.apply},
      {"xi", m.params.xi},
      {"lambda_min_applied", m.lambda_min_applied},
      {"final_mode", {{side_name, std::string(monitor::to_string(m.sup->mode()))}}},
      {"peer_final_mode",
       peer_mode_ < 0 ? json(nullptr) : json(std::string(monitor::to_string(static_cast<monitor::Mode>(peer_mode_))))},
      {"assembled", s.assembled},
      {"dissipation_windows", s.dissipation_windows},
      {"dissipation_windows_violated", s.dissipation_windows_violated},
      {"dissipation_worst_ratio", s.dissipation_worst_ratio},
      {"bound_radius", finite_or_null(s.bound_radius)},
      {"bound_max_ratio", s.bound_max_ratio},
      {"history_truncated", s.history_truncated},
      {"checks", sim::monitor_checks_json(s, m.bound_with_forces)},
      {"passivity",
       {{"control", m.pass_control},
        {"min_observed_w", std::isfinite(m.pass.min_observed()) ? m.pass.min_observed() : 0.0},
        {"dissipated_J", m.pass.dissipated()},
        {"active_steps", m.pass.active_steps()},
        {"energy_in_J", m.pass.e_in()},
        {"energy_out_J", m.pass.e_out()},
        {"peer_energy_in_J", m.e_in_peer}}},
      {"delay_uncertainty_s", opt_.delay_uncertainty_s},
      {"peer_timeout_s", opt_.peer_timeout_s}};
}

}  // namespace teleop::node
