#include "teleop/node/options.hpp"

#include <CLI/CLI.hpp>

namespace teleop::node {

void add_node_options(CLI::App& app, NodeOptions& o) {
  app.add_option("--config", o.config, "scenario YAML, the same files as teleop_sim (sim/scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a scenario key: dotted.key=value (YAML value), repeatable");
  app.add_option("--dds", o.dds, "DDS vendor")->check(CLI::IsMember({"fastdds", "cyclonedds"}))->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--log", o.log_dir, "output directory for log.csv, summary.json and plots (created)");
  app.add_option("--duration", o.duration_s, "session length in s (default: the scenario's duration_s)");
  app.add_option("--qos", o.qos_file, "QoS profile YAML (default: built-in, = deploy/qos/default.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--fifo", o.fifo_priority, "SCHED_FIFO priority for the control loop (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  app.add_flag("--mlock", o.mlock, "lock all memory (mlockall)");
  app.add_option("--spin-us", o.spin_us,
                 "wake this many us before each deadline and spin to it: removes the timer's wake-up latency "
                 "from every tick for that much busy CPU per period (0: sleep to the deadline)")
      ->check(CLI::Range(0, 500))
      ->capture_default_str();
  app.add_flag("--clock-sync", o.clock_sync,
               "leader: before the session, measure the offset to the follower's clock (NTP-style ClockSync "
               "exchange, as teleop_clock) and run the session on the follower's clock; for two machines "
               "without a common time source (the follower always answers)");
  app.add_option("--clock-sync-exchanges", o.clock_sync_exchanges, "ClockSync requests for that estimate (50 Hz)")
      ->check(CLI::Range(4, 10000))
      ->capture_default_str();
  app.add_option("--clock-shift-ms", o.clock_shift_ms,
                 "testing: run this node's clock this far ahead of CLOCK_REALTIME (a machine whose clock is off)")
      ->capture_default_str();
  app.add_option("--clock-drift-ppm", o.clock_drift_ppm,
                 "testing: and run it this much fast from the node's start (a machine whose oscillator is off)")
      ->check(CLI::Range(-10000.0, 10000.0))
      ->capture_default_str();
  app.add_option("--cpu", o.cpu, "pin the control loop to this CPU (-1: no pinning)");
  app.add_option("--peer-timeout", o.peer_timeout_s, "seconds to wait for a compatible peer before giving up (exit 4)")
      ->capture_default_str();
  app.add_option("--session-id", o.session_id, "session id announced and required of the peer (0: any)")
      ->capture_default_str();
  app.add_option("--hold-timeout", o.hold_timeout_s, "peer silence (s) that puts the node in hold")
      ->capture_default_str();
  app.add_option("--resync-speed", o.resync_speed_m_s, "max reference speed (m/s) when a peer comes back")
      ->capture_default_str();
  app.add_option("--late-margin", o.late_margin_s, "samples older than Tbar + this (s) are rejected as too late")
      ->capture_default_str();
  app.add_option("--max-abs", o.max_abs, "samples with |x|, |xdot| or |force| above this are rejected")
      ->capture_default_str();
  app.add_flag("--observe-only", o.observe_only,
               "run the monitors and the supervisor but apply none of its actions (torque, lambda, reference)");
  app.add_option("--delay-uncertainty", o.delay_uncertainty_s,
                 "a one-way delay within Tbar + this (s) counts as within its bound (clocks, transport hop)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--monitor-rate", o.monitor_rate_hz, "MonitorReport publication rate (Hz)")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_flag("--playout", o.playout,
               "pass the peer's states through a playout buffer at the constant Tbar of that direction "
               "(the law sees exactly Tbar; clocks synchronised, or the leader with --clock-sync)");
  // No --no-plots=VALUE: CLI11 2.1 converts a negated flag's value with std::stoll and lets its
  // std::out_of_range escape parse() (e.g. --no-plots=99999999999999999999), ending the process.
  app.add_flag("!--no-plots", o.plots, "skip the gnuplot PNGs")->disable_flag_override();
  app.add_flag("-q,--quiet", o.quiet, "no start-up and end messages on stdout");
  if (o.role == transport::Role::leader) {  // a person's device instead of the schedule (docs/input.md)
    app.add_option("--input", o.input,
                   "what moves the leader: scenario (the operator schedule), spacemouse (spacenavd through libspnav), "
                   "gamepad (libevdev), browser (the page of teleop_dashboard --allow-input on this domain, over DDS)")
        ->check(CLI::IsMember({"scenario", "spacemouse", "gamepad", "browser"}))
        ->capture_default_str();
    app.add_option("--input-device", o.input_device,
                   "--input spacemouse: spacenavd's socket (default: libspnav's search: SPNAV_SOCKET, /etc/spnavrc, "
                   "/var/run/spnav.sock); --input gamepad: the evdev node, e.g. /dev/input/event5");
  }
  if (o.role == transport::Role::follower) {  // --plant hardware (docs/hil.md)
    app.add_option("--serial", o.serial,
                   "--plant hardware: serial device of the pneumatic board (default: the config's)");
    app.add_option("--natnet", o.natnet, "--plant hardware: NatNet server (Motive) address (default: the config's)");
    app.add_option("--hardware-config", o.hardware_config,
                   "--plant hardware: bridge YAML (default: bridge/config/rig_emulated.yaml of the source tree)")
        ->check(CLI::ExistingFile);
  }
}

}  // namespace teleop::node
