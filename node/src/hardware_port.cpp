#include "teleop/node/hardware_port.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace teleop::node {

const char* to_string(HardwareFailure f) noexcept {
  switch (f) {
    case HardwareFailure::kNone:
      return "none";
    case HardwareFailure::kBoardFault:
      return "pneumatic board latched a fault";
    case HardwareFailure::kBoardLost:
      return "pneumatic board not ready (unplugged?)";
    case HardwareFailure::kBoardSilent:
      return "pneumatic board silent (no telemetry)";
    case HardwareFailure::kMocapLost:
      return "motion capture stale";
    case HardwareFailure::kMocapImplausible:
      return "motion capture implausible (markers relabelled or swapped?)";
    case HardwareFailure::kValveStuck:
      return "pneumatic valve stuck";
  }
  return "?";
}

namespace {

bridge::HardwarePlantConfig load(const HardwarePortOptions& opt) {
  bridge::HardwarePlantConfig cfg = bridge::load_hardware_config(opt.config_file);
  if (!opt.serial.empty()) cfg.serial.device = opt.serial;
  if (!opt.natnet.empty()) {  // ADDR or ADDR:PORT (the command port; Motive's is 1510)
    const auto colon = opt.natnet.rfind(':');
    cfg.natnet.server_address = opt.natnet.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string port = opt.natnet.substr(colon + 1);
      char* end = nullptr;
      const long p = std::strtol(port.c_str(), &end, 10);
      if (port.empty() || *end != '\0' || p < 1 || p > 65535)
        throw std::runtime_error("--natnet: expected ADDR or ADDR:PORT, got '" + opt.natnet + "'");
      cfg.natnet.command_port = static_cast<std::uint16_t>(p);
    }
  }
  return cfg;
}

}  // namespace

HardwarePort::HardwarePort(const HardwarePortOptions& opt, const model::Model& controller_model)
    : model_(controller_model),
      n_(controller_model.dof()),
      stale_fail_s_(opt.stale_fail_s),
      board_silent_s_(opt.board_silent_s) {
  plant_ = std::make_unique<bridge::HardwarePlant>(load(opt));
  if (plant_->segments() != n_)
    throw std::invalid_argument(opt.config_file + ": the rig has " + std::to_string(plant_->segments()) +
                                " segments but the follower model has " + std::to_string(n_) +
                                " degrees of freedom (one segment per joint)");
  data_ = model_.make_data();
  q_ = qdot_ = tau_ = model::VecQ::Zero(n_);
  Xdot_ = force_ = model::VecX::Zero(model_.task_dim());
  model_.compute_kinematics(data_, q_, qdot_);
}

HardwarePort::~HardwarePort() {
  // Vent on the way out rather than wait for the board's watchdog (200 ms).
  if (plant_ && plant_->status().link == bridge::LinkState::kReady) (void)plant_->link().vent_all(bridge::Clock::now());
}

bool HardwarePort::start(double timeout_s, std::string& why) {
  const auto deadline = bridge::Clock::now() +
                        std::chrono::duration_cast<bridge::Clock::duration>(std::chrono::duration<double>(timeout_s));
  if (!plant_->start(deadline)) {
    why = "the pneumatic board did not become ready within " + std::to_string(timeout_s) + " s";
    return false;
  }
  // The first motion-capture frames follow SERVERINFO; wait for a fresh estimate too.
  while (bridge::Clock::now() < deadline) {
    measure(0.0);
    if (plant_->state().status == bridge::EstimateStatus::kFresh) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  why = "no motion-capture estimate (NatNet frames with every marker) within " + std::to_string(timeout_s) + " s";
  return false;
}

void HardwarePort::command(const model::VecQ& tau) noexcept {
  // While holding for the rig (estimate not fresh / board not ready) the law's torque acts on
  // a stale state: send nothing rather than push the robot blind.
  tau_ = hold_ ? model::VecQ::Zero(n_) : tau;
}

void HardwarePort::measure(double) noexcept {
  const auto now = bridge::Clock::now();
  for (int i = 0; i < n_; ++i) tau_out_[static_cast<std::size_t>(i)] = tau_[i];
  plant_->step(now, std::span<const double>(tau_out_.data(), static_cast<std::size_t>(n_)));
  const bridge::ConfigurationEstimate& e = plant_->state();
  const bridge::HardwareStatus& s = plant_->status();
  if (e.status != bridge::EstimateStatus::kNone) {
    q_ = e.q_now;  // the frame's estimate carried to now (configuration_estimator.hpp)
    qdot_ = e.qdot;
    qdot_noise_ = e.qdot_noise_std;
  }
  model_.compute_kinematics(data_, q_, qdot_);
  Xdot_.noalias() = data_.J * qdot_;  // (2.19) Xdot = J(q) qdot

  const bool link_ready = s.link == bridge::LinkState::kReady;
  // A ready link whose board has stopped talking (rebooting, hung) is no better than an
  // unplugged one: it neither applies our duties nor would tell us of a fault.
  const bool board_talking = s.telemetry_age_s >= 0 && s.telemetry_age_s <= board_silent_s_;
  const bool board_ok = link_ready && board_talking;
  // kHeld (a rejected frame, for at most hold_s) still carries a usable estimate: the estimator
  // bounds it; only stale (or none) and a board that is not ready make the node hold.
  const bool usable = e.status == bridge::EstimateStatus::kFresh || e.status == bridge::EstimateStatus::kHeld;
  hold_ = !(board_ok && usable);
  const bridge::LinkTelemetry& tm = plant_->link().telemetry();
  if (tm.valid && tm.received != last_telemetry_) {
    last_telemetry_ = tm.received;
    valves_.update(tm, bridge::to_seconds(tm.received));
  }
  if (failure_ != HardwareFailure::kNone) {
    // latched: the first cause is the one reported
  } else if (s.fault_bits != 0) {
    failure_ = HardwareFailure::kBoardFault;
    std::snprintf(detail_, sizeof detail_, "fault bits 0x%04x", unsigned{s.fault_bits});
  } else if (valves_.fault() != bridge::ValveFault::kNone) {
    failure_ = HardwareFailure::kValveStuck;
    std::snprintf(detail_, sizeof detail_,
                  "segment %d compartment %c %s: %.1f kPa at applied duty %+.3f (mean duty moved %+.3f) over %.2f s",
                  valves_.segment(), valves_.compartment() == 0 ? 'A' : 'B', to_string(valves_.fault()),
                  valves_.pressure_kpa(), valves_.duty(), valves_.duty_moved(), valves_.since_s());
  } else if (e.implausible) {
    failure_ = HardwareFailure::kMocapImplausible;
    std::snprintf(detail_, sizeof detail_, "q[%d] %.3f rad from the prediction in one frame, %u such frames",
                  e.jump_index, e.jump_rad, e.jumps);
  } else if (hold_) {
    if (!have_bad_since_) {
      have_bad_since_ = true;
      bad_since_ = now;
    } else if (std::chrono::duration<double>(now - bad_since_).count() > stale_fail_s_) {
      failure_ = !link_ready      ? HardwareFailure::kBoardLost
                 : !board_talking ? HardwareFailure::kBoardSilent
                                  : HardwareFailure::kMocapLost;
      std::snprintf(detail_, sizeof detail_, "for %.2f s (telemetry age %.3f s, estimate age %.3f s)",
                    std::chrono::duration<double>(now - bad_since_).count(), s.telemetry_age_s, e.age_s);
    }
  } else {
    have_bad_since_ = false;
  }
  if (hold_) tau_.setZero();
}

bool HardwarePort::healthy(double limit) const noexcept {
  return failure_ == HardwareFailure::kNone && q_.allFinite() && qdot_.allFinite() &&
         q_.cwiseAbs().maxCoeff() <= limit && qdot_.cwiseAbs().maxCoeff() <= limit && data_.h.allFinite();
}

}  // namespace teleop::node
