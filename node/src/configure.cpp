// The configure stage: everything decided from the command line and the files before any
// endpoint exists. A file, field and reason for every refusal (exit 2), exit 5 for a device or
// rig that is not there.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "teleop/node/compat.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/sim/model_factory.hpp"

namespace teleop::node {

using model::VecX;
using transport::Role;

void Console::say(const std::string& s) const {
  if (!quiet) std::printf("%s: %s\n", me, s.c_str()), std::fflush(stdout);
}
void Console::err(const std::string& s) const { std::fprintf(stderr, "%s: %s\n", me, s.c_str()); }

namespace {

// A device's mapping errors (input::resolve_device) are configuration errors (exit 2).
template <class Fn>
auto wrap_input(Fn&& fn) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw sim::ScenarioError(e.what());
  }
}

Stage check_options(const NodeOptions& o, NodeConfig& cfg) {
  if (o.duration_s >= 0) cfg.sc.duration_s = o.duration_s;
  if (cfg.sc.mode != sim::Mode::kTeleoperation || !cfg.sc.leader)
    return fail(kExitUsage, o.config + ": mode: a node session needs a teleoperation scenario (with a leader section)");
  if (!cfg.leader && o.plant != "sim" && o.plant != "hardware")
    return fail(kExitUsage, "--plant: expected sim or hardware, got '" + o.plant + "'");
  const auto vendor = transport::parse_vendor(o.dds);
  if (!vendor) return fail(kExitUsage, "--dds: expected fastdds or cyclonedds, got '" + o.dds + "'");
  cfg.vendor = *vendor;
  try {
    const transport::QosProfile qos =
        o.qos_file.empty() ? transport::default_qos_profile() : transport::load_qos_profile(o.qos_file);
    cfg.state_qos = qos.at(transport::kQosState);
    cfg.announce_qos = qos.at(transport::kQosAnnounce);
    cfg.monitor_qos = qos.at(transport::kQosMonitor);
    cfg.clock_qos = qos.at(transport::kQosClockSync);
    cfg.command_qos = qos.at_or_builtin(transport::kQosCommand);
  } catch (const transport::QosConfigError& e) {
    return fail(kExitUsage, e.what());
  }
  return std::nullopt;
}

bool device_input(const NodeOptions& o, const NodeConfig& cfg) {
  return cfg.leader && (o.input == "spacemouse" || o.input == "gamepad" || o.input == "browser");
}

// The leader's simulated arm moved by a device (--input): the device thread and its operator.
// Throws sim::ScenarioError for a mapping that does not fit the scenario.
Stage make_device_side(const NodeOptions& o, const Console& c, NodeConfig& cfg) {
  const sim::Scenario& sc = cfg.sc;
  const input::DeviceKind kind = o.input == "gamepad"   ? input::DeviceKind::gamepad
                                 : o.input == "browser" ? input::DeviceKind::browser
                                                        : input::DeviceKind::spacemouse;
  const VecX X0 = simulated_leader_start(sc);
  const input::DeviceSetup ds =
      wrap_input([&] { return input::resolve_device(sc.op.input, kind, X0, sc.file + ": operator.input"); });
  if (ds.shaper.kind == input::CommandKind::target && !(sc.op.stiffness > 0.0))
    throw sim::ScenarioError(sc.file + ": operator.stiffness: must be > 0 for a device's target command");
  input::ReaderOptions ro;
  ro.device = o.input_device;
  input::BrowserLink browser;  // the dashboard publishes on the leader's own domain
  browser.vendor = cfg.vendor;
  browser.domain = o.domain;
  browser.qos = cfg.command_qos;
  try {
    cfg.device_reader = input::open_device_reader(ds, ro, browser);
  } catch (const std::runtime_error& e) {
    return fail(kExitUnavailable, std::string("--input ") + o.input + ": " + e.what());
  }
  auto op = std::make_unique<input::DeviceOperator>(
      cfg.device_reader->slot(), input::CommandShaper(ds.shaper, X0),
      input::OperatorGains{sc.op.stiffness, sc.op.damping, sc.op.force_max, sc.op.input.hold_damping});
  cfg.device_op = op.get();
  cfg.setup = make_device_leader(sc, std::move(op));
  c.say("input: " + o.input + (o.input_device.empty() ? std::string() : " on " + o.input_device) +
        (kind == input::DeviceKind::browser
             ? ", from teleop_dashboard --allow-input: take control on its page and drag (docs/input.md)"
             : ", hold the engage button to move the leader (docs/input.md)"));
  return std::nullopt;
}

Stage make_side(const NodeOptions& o, const Console& c, NodeConfig& cfg) {
  const bool device = device_input(o, cfg);
  if (device && o.input == "gamepad" && o.input_device.empty())
    return fail(kExitUsage, "--input gamepad: --input-device /dev/input/eventN is required (ls -l /dev/input/by-id/)");
  if (cfg.leader && !device && o.input != "scenario")
    return fail(kExitUsage, "--input: expected scenario, spacemouse, gamepad or browser, got '" + o.input + "'");
  try {
    if (device) {
      if (Stage s = make_device_side(o, c, cfg)) return s;
    } else {
      cfg.setup = cfg.leader ? make_simulated_leader(cfg.sc) : make_simulated_follower(cfg.sc);
    }
    const sim::ModelSpec& ps = cfg.leader ? cfg.sc.follower.model : cfg.sc.leader->model;
    cfg.peer_dof = sim::make_model(ps, cfg.sc.file + ": " + cfg.peer_name + ".model")->dof();
  } catch (const sim::ScenarioError& e) {
    return fail(kExitUsage, e.what());
  }
  return std::nullopt;
}

// --plant hardware: the law and its model as for sim, the robot is the rig (docs/hil.md).
Stage attach_hardware(const NodeOptions& o, NodeConfig& cfg) {
  if (cfg.leader || o.plant != "hardware") return std::nullopt;
  HardwarePortOptions ho;
  ho.config_file = o.hardware_config.empty() ? std::string(TELEOP_DEFAULT_HARDWARE_CONFIG) : o.hardware_config;
  ho.serial = o.serial;
  ho.natnet = o.natnet;
  try {
    auto port = std::make_unique<HardwarePort>(ho, *cfg.setup.controller_model);
    cfg.hw = port.get();
    cfg.setup.robot = std::move(port);
  } catch (const std::invalid_argument& e) {
    return fail(kExitUnavailable, std::string("--plant hardware not available for this scenario: ") + e.what());
  } catch (const std::exception& e) {
    return fail(kExitUsage, e.what());
  }
  return std::nullopt;
}

}  // namespace

Stage configure(const NodeOptions& o, const Console& c, NodeConfig& cfg) {
  cfg.role = o.role;
  cfg.leader = o.role == Role::leader;
  cfg.peer_role = cfg.leader ? Role::follower : Role::leader;
  cfg.peer_name = transport::role_name(cfg.peer_role);
  try {
    cfg.sc = sim::load_scenario(o.config, o.sets);
  } catch (const sim::ScenarioError& e) {
    return fail(kExitUsage, e.what());
  }
  if (Stage s = check_options(o, cfg)) return s;
  if (Stage s = make_side(o, c, cfg)) return s;
  if (Stage s = attach_hardware(o, cfg)) return s;
  const sim::Scenario& sc = cfg.sc;
  cfg.nx = cfg.robot().task_dim();
  cfg.ndof = cfg.robot().dof();
  cfg.dt = 1.0 / sc.control_rate_hz;
  cfg.period_ns = static_cast<std::int64_t>(std::llround(1e9 * cfg.dt));
  cfg.tbar_in = cfg.leader ? sc.delay_follower_to_leader_s : sc.delay_leader_to_follower_s;
  cfg.tail_s = std::max(sc.delay_leader_to_follower_s, sc.delay_follower_to_leader_s) + 0.25;
  cfg.own_ann = make_announce(sc, o.role, o.session_id, cfg.nx);
  return std::nullopt;
}

}  // namespace teleop::node
