// The command line shared by teleop_leader and teleop_follower, as a typed struct, and the
// entry point that runs one node from it (returns an ExitCode).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "teleop/transport/messages.hpp"

namespace CLI {
class App;
}

namespace teleop::node {

struct NodeOptions {
  transport::Role role = transport::Role::unknown;
  std::string config;             // scenario YAML (the same files as teleop_sim)
  std::vector<std::string> sets;  // scenario overrides, dotted.key=value
  std::string dds = "fastdds";
  int domain = 0;
  std::string log_dir;       // empty: no files
  double duration_s = -1.0;  // < 0: the scenario's
  std::string qos_file;      // empty: built-in profile (= deploy/qos/default.yaml)
  int fifo_priority = 0;
  bool mlock = false;
  int cpu = -1;
  int spin_us = 0;                 // wake this long before each deadline and spin to it (0: sleep)
  bool clock_sync = false;         // leader: measure the offset to the follower's clock at the handshake
  int clock_sync_exchanges = 50;   // ClockSync requests (at 50 Hz) for that estimate
  double clock_shift_ms = 0.0;     // testing: this node's clock runs this far ahead of CLOCK_REALTIME
  double clock_drift_ppm = 0.0;    // testing: and this much faster, from the node's start
  double peer_timeout_s = 30.0;    // waiting for a compatible peer before the session
  std::uint32_t session_id = 0;    // 0: accept any
  std::string input = "scenario";  // leader: scenario | spacemouse | gamepad | browser (teleop_dashboard --allow-input)
  std::string input_device;        // leader --input: spacenavd socket or /dev/input/eventN
  std::string plant = "sim";       // follower: sim | hardware
  std::string serial;              // follower --plant hardware: the board's serial device (empty: the config's)
  std::string natnet;              // follower --plant hardware: Motive's address (empty: the config's)
  std::string hardware_config;     // follower --plant hardware: bridge YAML (empty: bridge/config/rig_emulated.yaml)
  double hold_timeout_s = 0.05;    // peer silence -> hold
  double resync_speed_m_s = 0.1;   // reference ramp speed when a peer comes back
  double late_margin_s = 0.1;      // a sample older than Tbar + this is too late
  double max_abs = 100.0;          // |x|, |xdot|, |force| above this are out of range
  double shutdown_hold_s = 0.2;    // follower: hold this long after SIGINT/SIGTERM before exiting
  bool observe_only = false;       // supervisor runs, its actions are not applied
  double delay_uncertainty_s = 0.002;  // delays within Tbar + this are within the bound (monitor)
  double monitor_rate_hz = 10.0;       // MonitorReport on monitor(role)
  bool playout = false;                // inbound states through a playout buffer at the constant Tbar
  bool plots = true;
  bool quiet = false;
};

// Adds every option to `app` (leader and follower differ only in --plant and the examples).
void add_node_options(CLI::App& app, NodeOptions& o);

// Runs the node to the end; returns an ExitCode (exit_codes.hpp). Prints its reasons on stderr.
[[nodiscard]] int run_node(const NodeOptions& o);

}  // namespace teleop::node
