// The follower's RobotPort on the pneumatic rig (or its emulators): bridge::HardwarePlant
// behind the node's robot contract. measure() services both links and reads the estimated
// configuration; X, Xdot come from the controller model's kinematics; command() stores tau,
// which the next measure() sends through the torque->PWM map. RT methods never allocate or throw.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "teleop/bridge/hardware_plant.hpp"
#include "teleop/bridge/valve_check.hpp"
#include "teleop/node/robot_port.hpp"

namespace teleop::node {

struct HardwarePortOptions {
  std::string config_file;    // bridge YAML (bridge/config/rig_emulated.yaml)
  std::string serial;         // empty: the config's serial.device
  std::string natnet;         // ADDR or ADDR:PORT; empty: the config's natnet.server
  double stale_fail_s = 1.0;  // motion capture stale (or the board not ready) this long ends the session
  // No TELEMETRY (the board sends it every 10 ms) for longer than this: the board is not
  // listening (rebooting, hung, a dead line), so the node holds as for a board that is not ready.
  // 0.2 s, as the estimator's hold_s: this host stalls ~100 ms at a time (docs/hil.md).
  double board_silent_s = 0.2;
};

// Why the rig cannot drive the session any more (kNone while it can).
enum class HardwareFailure {
  kNone,
  kBoardFault,        // the board latched a fault (fault bits in telemetry)
  kBoardLost,         // the link is not ready (unplugged, reconnecting, configuring) for stale_fail_s
  kBoardSilent,       // the link is up but no telemetry for board_silent_s, for stale_fail_s
  kMocapLost,         // the estimate stale for stale_fail_s
  kMocapImplausible,  // the estimator latched implausible jumps (markers relabelled)
  kValveStuck,        // bridge::ValveCheck: a compartment's pressure contradicts its valve's duty
};
[[nodiscard]] const char* to_string(HardwareFailure f) noexcept;

class HardwarePort final : public RobotPort {
 public:
  // Loads the bridge config (std::runtime_error "<file>: <field>: <reason>") and checks that
  // the rig has one segment per degree of freedom of `controller_model` (std::invalid_argument).
  HardwarePort(const HardwarePortOptions& opt, const model::Model& controller_model);
  ~HardwarePort() override;

  // Opens the serial link and NatNet and waits for the board (start-up). False with the
  // reason in `why` when the board does not become ready before the deadline.
  [[nodiscard]] bool start(double timeout_s, std::string& why);

  int dof() const noexcept override { return n_; }
  int task_dim() const noexcept override { return model_.task_dim(); }
  void measure(double t_s) noexcept override;
  const model::VecQ& q() const noexcept override { return q_; }
  const model::VecQ& qdot() const noexcept override { return qdot_; }
  double qdot_noise_std() const noexcept override { return qdot_noise_; }
  const model::VecX& X() const noexcept override { return data_.h; }
  const model::VecX& Xdot() const noexcept override { return Xdot_; }
  const model::VecX& force() const noexcept override { return force_; }  // no force sensor on the rig
  void command(const model::VecQ& tau) noexcept override;
  void advance(double, double) noexcept override {}  // the hardware runs by itself
  bool healthy(double limit) const noexcept override;

  // The node holds while this is true: the estimate is stale (occlusion or dropped frames for
  // longer than the estimator's hold_s) or the board is not ready (unplugged, reconnecting).
  // Torques are zeroed (the valves vent: a soft arm's safe state) meanwhile.
  [[nodiscard]] bool hold_requested() const noexcept { return hold_; }
  [[nodiscard]] HardwareFailure failure() const noexcept { return failure_; }
  // What failure() saw, with numbers ("" while none): which valve and its pressure, which
  // coordinate jumped by how much, the fault bits.
  [[nodiscard]] const char* failure_detail() const noexcept { return detail_; }
  [[nodiscard]] const bridge::LinkStats& link_stats() const noexcept { return plant_->link().stats(); }
  [[nodiscard]] const bridge::LinkTelemetry& telemetry() const noexcept { return plant_->link().telemetry(); }
  [[nodiscard]] const bridge::NatNetStats& mocap_stats() const noexcept { return plant_->mocap().stats(); }
  [[nodiscard]] const std::optional<tpu_hello>& hello() const noexcept { return plant_->link().hello(); }
  [[nodiscard]] std::string mocap_version() const { return bridge::natnet::to_text(plant_->mocap().stream_version()); }
  [[nodiscard]] const bridge::HardwareStatus& status() const noexcept { return plant_->status(); }
  [[nodiscard]] const bridge::ConfigurationEstimate& estimate() const noexcept { return plant_->state(); }

 private:
  const model::Model& model_;
  int n_;
  double stale_fail_s_;
  double board_silent_s_;
  std::unique_ptr<bridge::HardwarePlant> plant_;
  model::Data data_;
  model::VecQ q_, qdot_, tau_;
  double qdot_noise_ = 0.0;
  model::VecX Xdot_, force_;
  std::array<double, TPU_MAX_SEGMENTS> tau_out_{};
  bool hold_ = true;
  HardwareFailure failure_ = HardwareFailure::kNone;
  bool have_bad_since_ = false;
  bridge::Clock::time_point bad_since_{};
  bridge::ValveCheck valves_;
  bridge::Clock::time_point last_telemetry_{};
  char detail_[192] = "";
};

}  // namespace teleop::node
