// The monitors of core/monitor wired into the simulator: one NodeMonitor and one
// Supervisor per side, fed every control tick, the peer's storage terms carried over a
// link with the same delays as the state, optional time-varying links (core/delay link
// profiles), an optional playout buffer and, with `monitor.supervise: true`, the
// supervisor's actions applied to the torques (hold, damping, lambda via the scheduler).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "teleop/control/sides.hpp"
#include "teleop/delay/delay_line.hpp"
#include "teleop/delay/playout_buffer.hpp"
#include "teleop/delay/profile_yaml.hpp"
#include "teleop/monitor/config_yaml.hpp"
#include "teleop/monitor/lambda_scheduler.hpp"
#include "teleop/monitor/node_monitor.hpp"
#include "teleop/monitor/passivity_observer.hpp"
#include "teleop/monitor/supervisor.hpp"
#include "teleop/sim/records.hpp"

namespace teleop::sim {

struct Scenario;

// What the scenario file says (sections `monitor:`, `link:`, `playout:`), parsed at load time.
struct MonitoringSpec {
  monitor::MonitorSettings settings;            // monitor: (core/monitor's own fields)
  bool supervise = false;                       // monitor.supervise: apply the supervisor's actions
  double peer_timeout_s = 0.25;                 // monitor.peer_timeout_s/_ms: no sample this long = peer lost
  std::optional<delay::LinkProfiles> link;      // link: time-varying delays, loss (core/delay format)
  std::optional<delay::PlayoutConfig> playout;  // playout: constant Tbar_i (the scenario's delay bounds)
};

// Parses the three optional sections; errors "<file>: <field>: <reason>" (ScenarioError).
[[nodiscard]] MonitoringSpec parse_monitoring_spec(const YAML::Node& monitor, const YAML::Node& link,
                                                   const YAML::Node& playout, const std::string& file);

// The RTSBT constants of the checks from a teleoperation scenario's gains, delay bounds,
// robust/disturbance terms and operator force limit (the sim and the nodes use the same).
[[nodiscard]] monitor::RtsbtParams monitor_params(const Scenario& sc, int task_dim);

// The bound check's configuration, the same in teleop_sim and the nodes: the scenario's, with
// with_forces resolved (unset: Cor. 4.1.2 whenever mu_h or mu_e bounds a force, else Thm 4.1).
[[nodiscard]] monitor::BoundConfig bound_config(const monitor::MonitorSettings& ms, const monitor::RtsbtParams& p);

// Whether Thm 4.1's storage checks (dissipation, ultimate bound) cover the scenario's laws:
// RTSBT on both sides; ATSBT's storage needs the true Theta (NodeMonitorConfig::law_covered).
[[nodiscard]] bool storage_checks_cover(const Scenario& sc);

// The velocity gain whose sampled-data premise the monitor checks (sampled_gain_check.hpp):
// K of an explicit law, empty for the implicit one (it has no such premise).
[[nodiscard]] model::VecQ sampled_gain_k(const control::LawParams& law);

// The relative inertia uncertainty of one side's storage M (NodeMonitorConfig): 0 when the
// storage uses the truth; else the scenario's, or gamma / the smallest inertial Theta^0 entry
// (||Theta^0 - Theta|| <= gamma bounds every entry's error), 1 when gamma says nothing (ATSBT, gamma 0).
[[nodiscard]] double inertia_uncertainty(const control::LawParams& law, const model::Model& m, bool truth,
                                         const std::optional<double>& configured);

// summary.json's "checks" object of one side: every count with its denominator (peer samples
// offered -> assembled -> windows checked, each shortfall by reason), so "0 violations" of
// nothing checked cannot read as a pass. teleop_sim and the nodes write the same object.
[[nodiscard]] nlohmann::json monitor_checks_json(const monitor::MonitorSummary& s, bool bound_with_forces);

// Per-side signals for one tick, from the law output and the plant.
struct SideTick {
  const control::LawOutput* law = nullptr;
  model::VecQ q, qdot;   // controller coordinates
  model::VecX force_in;  // F_in with + sign (leader: F_h; follower: -F_e)
};

class SimMonitoring {
 public:
  // ctrl_*: the controllers' models (hold torque, J); mass_*: the models whose M the storage
  // uses (the truth plants in simulation; truth_models says so for the report).
  SimMonitoring(const MonitoringSpec& spec, const Scenario& sc, const model::Model& ctrl_leader,
                const model::Model& ctrl_follower, const model::Model& mass_leader, const model::Model& mass_follower,
                bool truth_models, double dt, const control::StateMsg& init_leader,
                const control::StateMsg& init_follower);
  ~SimMonitoring();

  // The state path when a link profile is given (otherwise the caller keeps its own lines).
  [[nodiscard]] bool owns_state_links() const noexcept;
  void send_state(bool from_leader, const control::StateMsg& m) noexcept;
  // The state the receiving side's law uses now (playout output or newest arrival).
  [[nodiscard]] const control::StateMsg& receive_state(bool at_leader, double t) noexcept;
  // The reference the follower's law gets (supervising): the remote state while the supervisor
  // runs, blended by its ramp towards the follower's own position at hold entry. The law keeps
  // regulating in hold (robust to Theta^0 != Theta), unlike a nominal hold torque.
  [[nodiscard]] const control::StateMsg& follower_reference(const control::StateMsg& remote,
                                                            const model::VecX& own_X) noexcept;
  // The reference the leader's law gets (supervising): the remote state blended by the leader's
  // ramp towards the leader's own tip, so an uncoupled leader keeps its gravity compensation and
  // feels no coupling force (as the nodes' gate does), instead of ramping out its whole torque.
  [[nodiscard]] const control::StateMsg& leader_reference(const control::StateMsg& remote, const model::VecX& own_X,
                                                          const model::VecX& own_Xdot) noexcept;
  // Lambda in force for the laws this tick (scheduler, when supervising); its rate.
  [[nodiscard]] double lambda() const noexcept;
  [[nodiscard]] double lambda_dot() const noexcept;

  // After both laws ran: feeds the monitors and supervisors, and (supervising) rewrites the
  // torque commands tau_l, tau_f in place. Returns the log values.
  const MonitorRecord& after_laws(double t, const SideTick& leader, const SideTick& follower, model::VecQ& tau_l,
                                  model::VecQ& tau_f) noexcept;

  // summary.json's "monitor" section.
  [[nodiscard]] nlohmann::json summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

}  // namespace teleop::sim

namespace teleop::sim {
// DIR/monitor.png from log.csv (gnuplot, like plots.hpp): V_1, V_2 and the bound (4.17)
// allows, ||z|| against the ultimate-bound radius, modes and lambda. False if gnuplot failed.
bool write_monitor_plot(const std::string& dir, const std::vector<std::string>& header, const Scenario& sc);
}  // namespace teleop::sim
