// The node's lifecycle, stage by stage (as ros2_control's configure -> activate -> run ->
// deactivate): configure (scenario, QoS, input, robot port) -> link (DDS endpoints) -> start the
// rig -> handshake (announce, match, compatibility) -> clock sync -> the tick loop (tick_loop.hpp)
// -> summary (node_summary.hpp). Each stage returns nullopt to go on, or how the node ends:
// errors are results, never exceptions past a stage.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "teleop/input/device_reader.hpp"
#include "teleop/node/clock_sync.hpp"
#include "teleop/node/exit_codes.hpp"
#include "teleop/node/hardware_port.hpp"
#include "teleop/node/options.hpp"
#include "teleop/node/peer_link.hpp"
#include "teleop/node/robot_port.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/transport/qos.hpp"

namespace teleop::node {

// How the node ends: the exit code and what to say (stderr for an error, stdout otherwise).
struct StageExit {
  int code = kExitOk;
  std::string message;
};
using Stage = std::optional<StageExit>;  // nullopt: on to the next stage
[[nodiscard]] inline Stage fail(int code, std::string message) { return StageExit{code, std::move(message)}; }

// The node's voice: "teleop_leader: ..." on stdout (unless --quiet) or stderr.
struct Console {
  const char* me = "teleop_node";
  bool quiet = false;
  void say(const std::string& s) const;
  void err(const std::string& s) const;
};

// Everything the configure stage decides, fixed for the rest of the run.
struct NodeConfig {
  bool leader = false;
  transport::Role role = transport::Role::unknown;
  transport::Role peer_role = transport::Role::unknown;
  const char* peer_name = "";
  sim::Scenario sc;
  transport::Vendor vendor = transport::Vendor::fastdds;
  transport::TopicQos state_qos, announce_qos, monitor_qos, clock_qos, command_qos;
  // Declared before `setup`, so the device thread outlives the operator reading its slot.
  std::unique_ptr<input::DeviceReader> device_reader;
  const input::DeviceOperator* device_op = nullptr;
  SideSetup setup;
  HardwarePort* hw = nullptr;  // --plant hardware: the port inside setup.robot
  int peer_dof = 0;
  // Derived from the scenario.
  int nx = 0, ndof = 0;
  double dt = 1e-3;
  std::int64_t period_ns = 1000000;
  double tbar_in = 0.0;  // the configured delay of the inbound direction
  double tail_s = 0.0;   // the session runs this long past the duration (the last samples' delay)
  transport::SessionAnnounce own_ann{};

  [[nodiscard]] RobotPort& robot() const { return *setup.robot; }
  [[nodiscard]] control::Side& side() const { return *setup.side; }
};

// configure: scenario and overrides, --plant / --dds / --input, QoS profile, the input device,
// the side (law, model, robot port), the rig's port (not yet started).
[[nodiscard]] Stage configure(const NodeOptions& o, const Console& c, NodeConfig& cfg);
// link: the DDS participant and endpoints.
[[nodiscard]] Stage open_link(const NodeOptions& o, const NodeConfig& cfg, SessionClock& clock,
                              std::unique_ptr<DdsPeerLink>& link);
// --plant hardware: the board ready and the motion capture fresh (a no-op otherwise).
[[nodiscard]] Stage start_hardware(const Console& c, const NodeConfig& cfg);
// handshake: a compatible announce, the state topic matched and (leader) a first follower state.
// An incompatible peer is refused (its reason on stderr) after our announce had time to reach it.
[[nodiscard]] Stage handshake(const NodeOptions& o, const Console& c, NodeConfig& cfg, DdsPeerLink& link,
                              transport::SessionAnnounce& peer_ann);

// The leader's --clock-sync: the offset to the follower's clock, applied before the first stamp.
struct ClockSyncOutcome {
  ClockProbeResult probe;
  std::uint64_t discarded = 0;  // follower states stamped on the uncorrected clock, dropped
};
[[nodiscard]] Stage sync_clock(const NodeOptions& o, const Console& c, const NodeConfig& cfg, DdsPeerLink& link,
                               SessionClock& clock, ClockSyncOutcome& out);

}  // namespace teleop::node
