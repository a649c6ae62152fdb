// run_node(): one node from configuration to summary. Start-up (may throw, ends in an exit
// code), the handshake (announce, match, compatibility), the 1 kHz loop on absolute
// deadlines (pre-roll, session, hold/resync, shutdown hold), then the summary.
//
// Session time: the leader's state stream starts at seq 1 on its tick grid; its stamps are
// nominal tick times on CLOCK_REALTIME. Both sides put t = 0 at
//   E = origin of the leader's stream + preroll,  preroll = 1 s + Tbar_r + Tbar_s,
// which the follower learns from any leader sample (origin = stamp - (seq - 1) period) long
// before E. Both therefore start together (to the clock offset between the hosts), as in
// teleop_sim, and every sample's stamp says which instant of the other side it shows.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "teleop/delay/stats.hpp"
#include "teleop/input/device_reader.hpp"
#include "teleop/node/clock_sync.hpp"
#include "teleop/node/compat.hpp"
#include "teleop/node/exit_codes.hpp"
#include "teleop/node/gate.hpp"
#include "teleop/node/hardware_port.hpp"
#include "teleop/node/options.hpp"
#include "teleop/node/playout.hpp"
#include "teleop/node/record_ring.hpp"
#include "teleop/node/robot_port.hpp"
#include "teleop/node/stream.hpp"
#include "teleop/node/supervision.hpp"
#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/runtime/realtime.hpp"
#include "teleop/runtime/shm_hygiene.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/sim/log_writer.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/plots.hpp"
#include "teleop/sim/summary.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

namespace teleop::node {

namespace {

using model::VecQ;
using model::VecX;
using transport::Role;
using transport::TaskSpaceState;

// Every stamp, arrival and event of the session is on this clock (clock_sync.hpp): the
// follower's CLOCK_REALTIME, and the leader's corrected by --clock-sync.
SessionClock g_clock;
std::int64_t realtime_ns() noexcept { return g_clock.now_ns(); }

// A device's mapping errors (input::resolve_device) are configuration errors (exit 2).
template <class Fn>
auto wrap_input(Fn&& fn) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw sim::ScenarioError(e.what());
  }
}

struct Arrival {
  TaskSpaceState msg;
  std::int64_t arrival_ns = 0;  // the session clock (g_clock) on the DDS thread
};

struct HistoryEntry {
  std::int64_t grid = INT64_MIN;
  sim::SideRecord rec;
  double penetration_m = 0.0;
  int mode = 0;  // this node's supervisor mode at that tick (monitor::Mode)
};

struct ModeEvent {
  double t_s = 0.0;
  std::int64_t rt_ns = 0;
  GateMode to = GateMode::sync;
  GateCause cause = GateCause::none;
  double silence_s = 0.0;
};

double preroll_s(const transport::SessionAnnounce& a) { return 1.0 + a.Tbar_r + a.Tbar_s; }

VecX to_vecx(const std::array<double, transport::kTaskDimMax>& a, int n) {
  VecX v(n);
  for (int i = 0; i < n; ++i) v[i] = a[static_cast<std::size_t>(i)];
  return v;
}

void fill(std::array<double, transport::kTaskDimMax>& a, const VecX& v) {
  for (Eigen::Index i = 0; i < v.size() && i < static_cast<Eigen::Index>(a.size()); ++i)
    a[static_cast<std::size_t>(i)] = v[i];
}

void write_own_history(const std::string& path, const std::vector<HistoryEntry>& history, double dt) {
  std::vector<const HistoryEntry*> rows;
  for (const auto& h : history)
    if (h.grid != INT64_MIN) rows.push_back(&h);
  std::sort(rows.begin(), rows.end(), [](const HistoryEntry* a, const HistoryEntry* b) { return a->grid < b->grid; });
  std::ofstream f(path);
  if (rows.empty()) return;
  const auto& r0 = rows.front()->rec;
  f << "t";
  auto head = [&](const char* n, Eigen::Index k) {
    for (Eigen::Index i = 0; i < k; ++i) f << "," << n << i + 1;
  };
  head("q", r0.q.size()), head("qdot", r0.qdot.size()), head("tau", r0.tau.size()), head("X", r0.X.size());
  head("Xdot", r0.Xdot.size()), head("e", r0.e.size());
  f << "\n";
  f.precision(9);
  for (const HistoryEntry* h : rows) {
    f << static_cast<double>(h->grid) * dt;
    for (const auto* v : {&h->rec.q, &h->rec.qdot, &h->rec.tau})
      for (Eigen::Index i = 0; i < v->size(); ++i) f << "," << (*v)[i];
    for (const auto* v : {&h->rec.X, &h->rec.Xdot, &h->rec.e})
      for (Eigen::Index i = 0; i < v->size(); ++i) f << "," << (*v)[i];
    f << "\n";
  }
}

}  // namespace

int run_node(const NodeOptions& o) {
  const bool leader = o.role == Role::leader;
  const Role peer_role = leader ? Role::follower : Role::leader;
  const char* me = leader ? "teleop_leader" : "teleop_follower";
  const char* peer_name = transport::role_name(peer_role);
  auto err = [&](const std::string& s) { std::fprintf(stderr, "%s: %s\n", me, s.c_str()); };
  auto say = [&](const std::string& s) {
    if (!o.quiet) std::printf("%s: %s\n", me, s.c_str()), std::fflush(stdout);
  };
  runtime::install_shutdown_handlers();
  // Killed Fast DDS writers leave data-sharing segments behind (DDS_NOTES): clear unused ones.
  {
    const auto shm = runtime::remove_stale_fastdds_shm();
    if (!shm.removed.empty()) say("removed " + std::to_string(shm.removed.size()) + " stale Fast DDS /dev/shm file(s)");
  }

  // ---- configuration (exceptions end here with the file, the field and the reason)
  sim::Scenario sc;
  try {
    sc = sim::load_scenario(o.config, o.sets);
  } catch (const sim::ScenarioError& e) {
    err(e.what());
    return kExitUsage;
  }
  if (o.duration_s >= 0) sc.duration_s = o.duration_s;
  if (sc.mode != sim::Mode::kTeleoperation || !sc.leader) {
    err(o.config + ": mode: a node session needs a teleoperation scenario (with a leader section)");
    return kExitUsage;
  }
  const bool hardware = !leader && o.plant == "hardware";
  if (!leader && o.plant != "sim" && !hardware) {
    err("--plant: expected sim or hardware, got '" + o.plant + "'");
    return kExitUsage;
  }
  const auto vendor = transport::parse_vendor(o.dds);
  if (!vendor) {
    err("--dds: expected fastdds or cyclonedds, got '" + o.dds + "'");
    return kExitUsage;
  }
  transport::TopicQos state_qos, announce_qos, monitor_qos, clock_qos, command_qos;
  try {
    const transport::QosProfile qos =
        o.qos_file.empty() ? transport::default_qos_profile() : transport::load_qos_profile(o.qos_file);
    state_qos = qos.at(transport::kQosState);
    announce_qos = qos.at(transport::kQosAnnounce);
    monitor_qos = qos.at(transport::kQosMonitor);
    clock_qos = qos.at(transport::kQosClockSync);
    command_qos = qos.at_or_builtin(transport::kQosCommand);
  } catch (const transport::QosConfigError& e) {
    err(e.what());
    return kExitUsage;
  }
  const bool device_input = leader && (o.input == "spacemouse" || o.input == "gamepad" || o.input == "browser");
  if (device_input && o.input == "gamepad" && o.input_device.empty()) {
    err("--input gamepad: --input-device /dev/input/eventN is required (ls -l /dev/input/by-id/)");
    return kExitUsage;
  }
  if (leader && !device_input && o.input != "scenario") {
    err("--input: expected scenario, spacemouse, gamepad or browser, got '" + o.input + "'");
    return kExitUsage;
  }
  // Declared before the setup, so the device thread outlives the operator reading its slot.
  std::unique_ptr<input::DeviceReader> device_reader;
  const input::DeviceOperator* device_op = nullptr;
  SideSetup setup;
  int peer_dof = 0;
  try {
    if (device_input) {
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
      browser.vendor = *vendor;
      browser.domain = o.domain;
      browser.qos = command_qos;
      try {
        device_reader = input::open_device_reader(ds, ro, browser);
      } catch (const std::runtime_error& e) {
        err(std::string("--input ") + o.input + ": " + e.what());
        return kExitUnavailable;
      }
      auto op = std::make_unique<input::DeviceOperator>(
          device_reader->slot(), input::CommandShaper(ds.shaper, X0),
          input::OperatorGains{sc.op.stiffness, sc.op.damping, sc.op.force_max, sc.op.input.hold_damping});
      device_op = op.get();
      setup = make_device_leader(sc, std::move(op));
      say("input: " + o.input + (o.input_device.empty() ? std::string() : " on " + o.input_device) +
          (kind == input::DeviceKind::browser
               ? ", from teleop_dashboard --allow-input: take control on its page and drag (docs/input.md)"
               : ", hold the engage button to move the leader (docs/input.md)"));
    } else {
      setup = leader ? make_simulated_leader(sc) : make_simulated_follower(sc);
    }
    const sim::ModelSpec& ps = leader ? sc.follower.model : sc.leader->model;
    peer_dof = sim::make_model(ps, sc.file + ": " + peer_name + ".model")->dof();
  } catch (const sim::ScenarioError& e) {
    err(e.what());
    return kExitUsage;
  }
  // --plant hardware: the law and its model as for sim, the robot is the rig (docs/hil.md).
  HardwarePort* hw = nullptr;
  if (hardware) {
    HardwarePortOptions ho;
    ho.config_file = o.hardware_config.empty() ? std::string(TELEOP_DEFAULT_HARDWARE_CONFIG) : o.hardware_config;
    ho.serial = o.serial;
    ho.natnet = o.natnet;
    try {
      auto port = std::make_unique<HardwarePort>(ho, *setup.controller_model);
      hw = port.get();
      setup.robot = std::move(port);
    } catch (const std::invalid_argument& e) {
      err(std::string("--plant hardware not available for this scenario: ") + e.what());
      return kExitUnavailable;
    } catch (const std::exception& e) {
      err(e.what());
      return kExitUsage;
    }
  }
  RobotPort& robot = *setup.robot;
  control::Side& side = *setup.side;
  const int nx = robot.task_dim();
  const int ndof = robot.dof();
  const double dt = 1.0 / sc.control_rate_hz;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 * dt));
  const double tbar_in = leader ? sc.delay_follower_to_leader_s : sc.delay_leader_to_follower_s;
  const double tail_s = std::max(sc.delay_leader_to_follower_s, sc.delay_follower_to_leader_s) + 0.25;
  const transport::SessionAnnounce own_ann = make_announce(sc, o.role, o.session_id, nx);

  // ---- transport: the DDS threads only push into `arrivals` (lock-free); the loop pops.
  transport::SpscRing<Arrival, 1024> arrivals;
  std::atomic<std::uint64_t> arrival_drops{0};
  std::optional<transport::Participant> part;
  std::optional<transport::Reader<TaskSpaceState>> state_reader;
  std::optional<transport::Writer<TaskSpaceState>> state_writer;
  std::optional<transport::Reader<transport::SessionAnnounce>> announce_reader;
  std::optional<transport::Writer<transport::SessionAnnounce>> announce_writer;
  std::optional<transport::Reader<transport::MonitorReport>> monitor_reader;
  std::optional<transport::Writer<transport::MonitorReport>> monitor_writer;
  std::optional<ClockServer> clock_server;
  g_clock.set_shift_ns(static_cast<std::int64_t>(std::llround(o.clock_shift_ms * 1e6)));
  g_clock.set_drift_ppm(o.clock_drift_ppm);
  runtime::set_inherited_priority_for_helper_threads(o.fifo_priority);  // DDS threads: FIFO below the loop
  try {
    transport::ParticipantOptions po;
    po.vendor = *vendor;
    po.domain_id = o.domain;
    po.name = me;
    part.emplace(po);
    transport::ReaderOptions ro;
    ro.rules.expected_role = peer_role;
    ro.rules.expected_dim = static_cast<std::uint8_t>(nx);
    ro.rules.max_abs = o.max_abs;
    ro.rules.check_seq = false;  // per-stream sequence checks are the node's (stream.hpp): a restarted peer
    ro.queue = false;
    state_reader.emplace(part->make_reader<TaskSpaceState>(transport::topics::state(peer_role), state_qos, ro,
                                                           [&arrivals, &arrival_drops](const TaskSpaceState& m) {
                                                             if (!arrivals.try_push(Arrival{m, realtime_ns()}))
                                                               arrival_drops.fetch_add(1, std::memory_order_relaxed);
                                                           }));
    state_writer.emplace(part->make_writer<TaskSpaceState>(transport::topics::state(o.role), state_qos));
    transport::ReaderOptions ra;
    ra.rules.expected_role = peer_role;
    ra.rules.check_seq = false;
    announce_reader.emplace(
        part->make_reader<transport::SessionAnnounce>(transport::topics::announce(peer_role), announce_qos, ra));
    announce_writer.emplace(
        part->make_writer<transport::SessionAnnounce>(transport::topics::announce(o.role), announce_qos));
    transport::ReaderOptions rm;
    rm.rules.expected_role = peer_role;
    rm.rules.check_seq = false;
    monitor_reader.emplace(
        part->make_reader<transport::MonitorReport>(transport::topics::monitor(peer_role), monitor_qos, rm));
    monitor_writer.emplace(
        part->make_writer<transport::MonitorReport>(transport::topics::monitor(o.role), monitor_qos));
    if (!leader)
      clock_server.emplace(*part, clock_qos, g_clock);  // a --clock-sync leader asks; costs nothing otherwise
  } catch (const transport::TransportError& e) {
    err(std::string("transport: ") + e.what());
    return kExitTransport;
  }
  if (hw) {
    std::string why;
    bool ok = false;
    try {
      ok = hw->start(5.0, why);
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (!ok) {
      err("--plant hardware not available: " + why);
      return kExitUnavailable;
    }
    say("pneumatic board ready, motion capture fresh");
  }
  if (!announce_writer->write(own_ann)) err("warning: first announce write failed (retried)");
  say(std::string("on ") + o.dds + " domain " + std::to_string(o.domain) + ", scenario " + sc.name + " (" +
      model_pair(sc) + "), waiting for the " + peer_name);

  // ---- handshake: matched + compatible announce (+ leader: the follower's first state)
  transport::SessionAnnounce peer_ann{};
  bool have_ann = false;
  const auto wait_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.peer_timeout_s);
  for (;;) {
    if (runtime::shutdown_requested()) {
      say("shutdown before the session started");
      return kExitOk;
    }
    transport::SessionAnnounce a;
    if (announce_reader->take_latest(a)) {
      if (auto mm = check_compatible(own_ann, a)) {
        err(std::string("refused ") + peer_name + ": incompatible session: " + mm->message());
        // Keep our announce up until the peer's reader has matched it (discovery is asymmetric
        // across vendors: we may have its announce long before it has ours), then a little
        // longer for the reliable delivery, so the peer can see it and refuse too.
        // The announce is re-written every 100 ms meanwhile: a fresh sample goes out as soon as
        // the peer has matched our writer, instead of waiting for the next reliable heartbeat.
        const auto linger_end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        auto matched_at = std::chrono::steady_clock::time_point::max();
        while (std::chrono::steady_clock::now() < linger_end && !runtime::shutdown_requested()) {
          const auto now = std::chrono::steady_clock::now();
          if (announce_writer->matched() > 0 && matched_at == std::chrono::steady_clock::time_point::max()) {
            matched_at = now;
          }
          if (now - matched_at > std::chrono::seconds(3)) break;
          (void)announce_writer->write(own_ann);
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        return kExitIncompatible;
      }
      peer_ann = a;
      have_ann = true;
    }
    const bool matched = state_reader->matched() > 0;
    const bool got_state = !leader || arrivals.size() > 0;
    if (have_ann && matched && got_state) break;
    robot.measure(0.0);  // hardware: heartbeats keep the board's watchdog (200 ms) quiet
    if (std::chrono::steady_clock::now() > wait_until) {
      std::string missing = !have_ann ? "no announce" : !matched ? "state topic not matched" : "no state sample";
      err(std::string("no compatible ") + peer_name + " within " + std::to_string(o.peer_timeout_s) + " s (" + missing +
          ")");
      return kExitNoPeer;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  say(std::string(peer_name) + " compatible (" + model_pair(sc) + ", lambda " + std::to_string(sc.gains.lambda) + ")");

  // ---- clock: a --clock-sync leader moves onto the follower's clock before its first stamp
  ClockProbeResult clock_probe;
  std::uint64_t clock_discarded = 0;
  if (!leader && o.clock_sync) say("--clock-sync is the leader's: the follower's clock is the session's (it answers)");
  if (leader && o.clock_sync) {
    try {
      clock_probe = probe_clock_offset(*part, clock_qos, g_clock, o.clock_sync_exchanges, 50.0, 5.0);
    } catch (const transport::TransportError& e) {
      err(std::string("--clock-sync: transport: ") + e.what());
      return kExitTransport;
    }
    if (!clock_probe.estimate) {
      err("--clock-sync: no clock estimate from the follower (" + std::to_string(clock_probe.replies) + " replies to " +
          std::to_string(clock_probe.requests) +
          " requests; a relay between them needs a 'clock' link in its profile, deploy/profiles/)");
      return kExitNoPeer;
    }
    g_clock.set_offset_ns(clock_probe.estimate->offset_ns);
    // The follower's states that came meanwhile were stamped on the uncorrected clock (and the
    // ring overflowed while nobody popped): discarded, not counted as rejects of the session.
    Arrival stale;
    while (arrivals.try_pop(stale)) ++clock_discarded;
    clock_discarded += arrival_drops.exchange(0);
    char line[160];
    std::snprintf(line, sizeof line, "clock offset to the follower %+.3f ms +- %.3f ms (%zu of %llu exchanges)",
                  static_cast<double>(clock_probe.estimate->offset_ns) * 1e-6,
                  clock_probe.estimate->uncertainty_s * 1e3, clock_probe.estimate->samples,
                  static_cast<unsigned long long>(clock_probe.requests));
    say(line);
  }

  // ---- output
  std::unique_ptr<sim::CsvLog> csv;
  std::vector<std::string> header;
  try {
    if (!o.log_dir.empty()) {
      std::filesystem::create_directories(o.log_dir);
      csv = std::make_unique<sim::CsvLog>(o.log_dir + "/log.csv", leader ? ndof : peer_dof, leader ? peer_dof : ndof,
                                          nx, true);
      header = csv->header();
    }
  } catch (const std::exception& e) {
    err(std::string("--log: ") + e.what());
    return kExitUsage;
  }
  sim::SummaryBuilder summary(sc.name, sim::full_schedule(sc.op.schedule, sc.duration_s), !sc.obstacles.empty(),
                              !sc.walls.empty());
  const auto log_every =
      static_cast<std::int64_t>(std::max(1.0, std::round(sc.control_rate_hz / sc.output.log_rate_hz)));

  // Rows are assembled in the loop (own history + the peer's sample of the same instant)
  // and summarised / written by this thread, so file I/O never stalls a tick.
  RecordRing<sim::TickRecord> rows(4096);
  std::atomic<bool> writer_stop{false};
  std::uint64_t rows_written = 0;
  std::thread writer([&] {
    sim::TickRecord r;
    // log.csv goes to the kernel about once a second: a node killed mid-session keeps its rows.
    auto flush_at = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    for (;;) {
      if (csv && std::chrono::steady_clock::now() >= flush_at) {
        (void)csv->flush();
        flush_at += std::chrono::seconds(1);
      }
      bool any = false;
      while (rows.try_pop(r)) {
        any = true;
        summary.add(r);
        const auto k = static_cast<std::int64_t>(std::llround(r.t_s / dt));
        if (csv && k % log_every == 0) csv->write(r);
        ++rows_written;
      }
      if (!any) {
        if (writer_stop.load(std::memory_order_acquire)) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  });

  // ---- real-time set-up of this (the loop) thread
  runtime::RealtimeOptions rto;
  rto.lock_memory = o.mlock;
  rto.fifo_priority = o.fifo_priority;
  rto.cpu = o.cpu;
  const runtime::RealtimeReport rtr = runtime::apply_realtime(rto);
  if (!rtr.problems.empty()) err("warning: " + rtr.problems);

  // ---- loop state, all allocated here
  const auto H = static_cast<std::size_t>(
      std::ceil((std::max(sc.delay_leader_to_follower_s, sc.delay_follower_to_leader_s) + o.late_margin_s + 1.0) / dt));
  std::vector<HistoryEntry> history(H);
  for (auto& h : history) {
    h.rec.q = VecQ::Zero(ndof);
    h.rec.qdot = VecQ::Zero(ndof);
    h.rec.tau = VecQ::Zero(ndof);
    h.rec.X = h.rec.Xdot = h.rec.e = h.rec.force = VecX::Zero(nx);
  }
  sim::SideRecord remote_rec;
  remote_rec.present = false;
  remote_rec.q = remote_rec.qdot = remote_rec.tau = VecQ::Zero(peer_dof);
  remote_rec.X = remote_rec.Xdot = remote_rec.e = remote_rec.force = VecX::Zero(nx);
  sim::TickRecord row;
  row.reference = VecX::Zero(nx);
  std::vector<ModeEvent> events(256);
  std::size_t n_events = 0;
  std::uint64_t events_dropped = 0;
  delay::Histogram one_way(5e-6, 1000000);  // 5 us bins up to 5 s
  // Nominal tick time -> the state's write call: the sender's share of one_way (wake-up + step).
  delay::Histogram publish_lateness(1e-6, 100000);
  InboundStream stream(period_ns, static_cast<std::int64_t>(std::llround((tbar_in + o.late_margin_s) * 1e9)),
                       static_cast<std::int64_t>(std::llround(o.late_margin_s * 1e9)));
  GateConfig gc;
  gc.hold_timeout_s = o.hold_timeout_s;
  gc.resync_speed_m_s = o.resync_speed_m_s;
  gc.hold_tracks_self = leader;
  HoldGate gate(gc, nx);
  SupervisionOptions sopt;
  sopt.apply = !o.observe_only;
  // The gate freezes the reference on a short silence (--hold-timeout, 50 ms); the supervisor's
  // peer_lost needs monitor.peer_timeout (0.25 s, as teleop_sim; at least the gate's), so a loaded
  // host's 50-100 ms stalls do not cost a full hold -> sync -> run recovery every time.
  sopt.peer_timeout_s = std::max(o.hold_timeout_s, sc.monitoring.peer_timeout_s);
  sopt.delay_uncertainty_s = o.delay_uncertainty_s;
  NodeSupervision supervision(sc, leader, *setup.controller_model, dt, sopt);
  std::array<double, NodeSupervision::kTerms> own_terms{};
  VecQ tau_cmd = VecQ::Zero(ndof);
  VecX force_in = VecX::Zero(nx);
  transport::MonitorReport report{};
  report.role = o.role;
  report.session_id = o.session_id;
  const auto report_every =
      static_cast<std::uint64_t>(std::max(1.0, std::round(sc.control_rate_hz / o.monitor_rate_hz)));
  std::uint64_t reports_sent = 0, peer_reports = 0;
  VecX rX = VecX::Zero(nx), rXdot = VecX::Zero(nx), rF = VecX::Zero(nx);
  bool have_remote = false;
  std::optional<InboundPlayout> playout;
  if (o.playout) playout.emplace(tbar_in, dt, tbar_in + o.late_margin_s, nx);
  std::int64_t last_arrival_ns = 0;
  std::uint64_t accepted = 0, rows_unassembled = 0, rows_dropped = 0, incompatible_announces = 0;
  bool peer_compatible = true;
  double max_speed_resync = 0.0, max_speed_run = 0.0, hold_time_s = 0.0;
  control::StateMsg ref;
  ref.X = VecX::Zero(nx);
  ref.Xdot = VecX::Zero(nx);
  TaskSpaceState out{};
  out.role = o.role;
  out.session_id = o.session_id;
  out.period_ns = period_ns;
  out.dim = static_cast<std::uint8_t>(nx);

  std::int64_t E = 0;  // session epoch (CLOCK_REALTIME ns)
  bool have_E = false, session = false, diverged = false, shutdown_seen = false;
  double late_start_s = 0.0, t = 0.0, shutdown_t = 0.0;
  std::string divergence_reason;
  auto record_event = [&](GateMode to, GateCause cause, double silence) {
    if (n_events < events.size())
      events[n_events++] = ModeEvent{t, realtime_ns(), to, cause, silence};
    else
      ++events_dropped;
  };
  // A peer sample can arrive before this node's own tick of the same instant (a direct link,
  // delay below a period, loops out of phase): it waits here for that tick instead of being lost,
  // else the summary would cover only the instants at which this loop happened to run first.
  constexpr std::size_t kEarly = 64;
  std::vector<TaskSpaceState> early(kEarly);
  std::vector<std::int64_t> early_grid(kEarly, INT64_MIN);
  std::int64_t own_grid = INT64_MIN;  // newest instant in the own history
  std::uint64_t rows_early = 0;
  auto assemble = [&](const TaskSpaceState& m) {
    const auto g =
        static_cast<std::int64_t>(std::llround(static_cast<double>(m.stamp_ns - E) / static_cast<double>(period_ns)));
    const double ts = static_cast<double>(g) * dt;
    if (g < 0 || ts >= sc.duration_s - 0.5 * dt) return;
    const HistoryEntry& h = history[static_cast<std::size_t>(g) % H];
    if (h.grid != g) {
      if (g > own_grid && g - own_grid <= static_cast<std::int64_t>(kEarly)) {
        const std::size_t slot = static_cast<std::size_t>(g) % kEarly;
        early[slot] = m;
        early_grid[slot] = g;
        ++rows_early;
        return;
      }
      ++rows_unassembled;
      return;
    }
    for (int i = 0; i < nx; ++i) {
      remote_rec.X[i] = m.x[static_cast<std::size_t>(i)];
      remote_rec.Xdot[i] = m.xdot[static_cast<std::size_t>(i)];
      remote_rec.force[i] = m.force[static_cast<std::size_t>(i)];
    }
    row.t_s = ts;
    row.leader = leader ? h.rec : remote_rec;
    row.follower = leader ? remote_rec : h.rec;
    row.reference = row.leader.X;
    row.sync_error_m = (row.follower.X - row.leader.X).norm();
    row.penetration_m = leader ? 0.0 : h.penetration_m;
    row.monitor = supervision.record();
    (leader ? row.monitor.mode_r : row.monitor.mode_s) = h.mode;
    if (!rows.try_push(row)) ++rows_dropped;
  };

  runtime::PeriodicLoop loop(period_ns);
  loop.set_wake_ahead_ns(static_cast<std::int64_t>(o.spin_us) * 1000);
  loop.start();
  std::int64_t first_deadline = 0, g_prev = INT64_MIN, steps = 1;
  std::uint64_t caught_up = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::int64_t stream_wait_deadline =
      runtime::monotonic_ns() + static_cast<std::int64_t>(std::llround(o.peer_timeout_s * 1e9));
  for (std::uint64_t tick = 0;; ++tick) {
    (void)loop.wait_next();
    const std::int64_t dl = loop.deadline_ns();
    if (tick == 0) first_deadline = dl;
    const std::int64_t now_rt = g_clock.now_at(dl);  // nominal tick time on the session clock: stamps sit on the grid
    out.seq = 1 + static_cast<std::uint64_t>((dl - first_deadline) / period_ns);
    if (leader && !have_E) {
      E = now_rt + static_cast<std::int64_t>(std::llround(preroll_s(own_ann) * 1e9));
      have_E = true;
    }

    Arrival a;
    while (arrivals.try_pop(a)) {
      const StreamVerdict v = stream.accept(a.msg, a.arrival_ns);
      if (!v.accepted) continue;
      ++accepted;
      one_way.add(v.age_s);
      if (v.new_stream && !leader && !have_E) {
        E = stream.origin_ns() + static_cast<std::int64_t>(std::llround(preroll_s(peer_ann) * 1e9));
        have_E = true;
      }
      if (playout) {
        playout->push(a.msg, a.arrival_ns);
      } else {
        rX = to_vecx(a.msg.x, nx);
        rXdot = to_vecx(a.msg.xdot, nx);
      }
      rF = to_vecx(a.msg.force, nx);
      have_remote = true;
      last_arrival_ns = a.arrival_ns;
      // Delayed assembly (as teleop_sim): the peer's terms for its stamp meet ours of that instant.
      supervision.on_peer_energy(a.msg.energy_in);
      if (session)
        (void)supervision.on_peer_state(static_cast<double>(a.msg.stamp_ns - E) * 1e-9, v.age_s, rX, a.msg.storage,
                                        a.msg.storage_count);
      if (have_E) assemble(a.msg);
    }
    if (tick % 10 == 0) {
      transport::MonitorReport pr;
      if (monitor_reader->take_latest(pr)) {
        supervision.on_peer_report(pr);
        ++peer_reports;
      }
    }
    if (tick % 100 == 0) {  // a peer that restarted announces again; refuse its stream if incompatible
      transport::SessionAnnounce an;
      if (announce_reader->take_latest(an)) {
        const bool ok = !check_compatible(own_ann, an);
        if (!ok) ++incompatible_announces;
        peer_compatible = ok;
      }
    }

    // With the playout the law sees the state due now (stamp + Tbar_in); until one is due, the
    // newest one (only in the pre-roll: the stream runs longer than Tbar before t = 0).
    if (playout && have_remote && !playout->output(now_rt, rX, rXdot) && a.msg.dim != 0) {
      rX = to_vecx(a.msg.x, nx);
      rXdot = to_vecx(a.msg.xdot, nx);
    }
    if (have_E) t = static_cast<double>(now_rt - E) * 1e-9;
    if (!session && have_E && now_rt >= E - period_ns / 2) {
      session = true;
      late_start_s = t;
      // Started after the session did (a restart mid-session): hold here and resync, never a
      // jump onto a peer that is elsewhere by now (measured by the fault campaign: 2.4 Nm at once).
      // 0.5 s: a host stall at start-up (100-200 ms on a loaded VM) is still a session start.
      constexpr double kLateJoinS = 0.5;
      const bool joined_late = late_start_s > kLateJoinS;
      gate.start(robot.X(), joined_late);
      record_event(joined_late ? GateMode::hold : GateMode::run,
                   joined_late ? GateCause::late_join : GateCause::session_start, 0.0);
      loop.stats().reset();
    }
    if (!session && !have_E && runtime::monotonic_ns() > stream_wait_deadline) {
      err(std::string("no state stream from the ") + peer_name + " within " + std::to_string(o.peer_timeout_s) + " s");
      writer_stop = true;
      writer.join();
      return kExitNoPeer;
    }
    if (runtime::shutdown_requested() && !shutdown_seen) {
      shutdown_seen = true;
      shutdown_t = t;
    }

    // Ticks the loop had to skip (overrun) are caught up here, each a full closed-loop control
    // tick with the newest peer state, so the simulated plant stays on the wall clock and the
    // loop never runs open (up to 100 ticks; beyond that time is lost and counted as missed).
    const auto g_now =
        have_E
            ? static_cast<std::int64_t>(std::llround(static_cast<double>(now_rt - E) / static_cast<double>(period_ns)))
            : 0;
    steps = session ? std::clamp<std::int64_t>(g_prev == INT64_MIN ? 1 : g_now - g_prev, 1, 100) : 1;
    if (session) g_prev = g_now;
    if (steps > 1) caught_up += static_cast<std::uint64_t>(steps - 1);
    for (std::int64_t k = 0; k < steps; ++k) {
      const std::int64_t g = g_now - (steps - 1 - k);
      const double tk = static_cast<double>(g) * dt;
      robot.measure(session ? tk : 0.0);
      if (session) {
        GateInput in;
        in.silence_s = have_remote ? static_cast<double>(realtime_ns() - last_arrival_ns) * 1e-9 : 1e9;
        in.peer_matched = state_reader->matched() > 0;
        in.peer_alive = peer_compatible && !(hw && hw->hold_requested());  // the rig asks to hold
        in.shutdown = shutdown_seen && !leader;
        in.remote_X = have_remote ? &rX : nullptr;
        in.remote_Xdot = have_remote ? &rXdot : nullptr;
        in.own_X = &robot.X();
        in.coupling_allowed = supervision.coupling_allowed();
        PeerStatus peer;
        peer.alive = have_remote && in.silence_s <= sopt.peer_timeout_s && in.peer_matched && in.peer_alive;
        peer.synced = have_E && peer_compatible;
        const GateOutput& gout = gate.update(in, dt);
        if (gout.changed) record_event(gout.mode, gout.cause, in.silence_s);
        ref.X = gout.X_ref;
        ref.Xdot = gout.Xdot_ref;
        const double speed = robot.Xdot().norm();
        if (gout.mode == GateMode::resync) max_speed_resync = std::max(max_speed_resync, speed);
        if (gout.mode == GateMode::run) max_speed_run = std::max(max_speed_run, speed);
        if (gout.mode == GateMode::hold) hold_time_s += dt;
        if (supervision.applying()) side.law().set_lambda(supervision.lambda(), supervision.lambda_dot());
        const control::LawOutput& lo = side.step(tk, robot.q(), robot.qdot(), ref, dt);
        tau_cmd = lo.tau;
        force_in = leader ? robot.force() : VecX(-robot.force());  // F_in: F_h, -F_e (4.18)
        own_terms = supervision.after_law(tk, lo, robot.q(), robot.qdot(), force_in, peer, tau_cmd);
        side.law().note_applied_torque(tau_cmd);  // what the plant gets, for the implicit step's observer
        robot.command(tau_cmd);
        if (g >= 0) {
          HistoryEntry& h = history[static_cast<std::size_t>(g) % H];
          h.grid = g;
          own_grid = g;
          h.rec.present = true;
          h.rec.q = robot.q();
          h.rec.qdot = robot.qdot();
          h.rec.tau = tau_cmd;
          h.rec.X = robot.X();
          h.rec.Xdot = robot.Xdot();
          h.rec.e = lo.e;
          h.rec.force = robot.force();
          h.rec.robust_inside = lo.robust_layer.inside;
          h.rec.disturbance_inside = lo.disturbance_layer.inside;
          h.rec.saturated = lo.limits.saturated;
          h.rec.implicit_fallback = lo.implicit_fallback;
          h.penetration_m = robot.penetration_m();
          h.mode = static_cast<int>(supervision.mode());
          const std::size_t es = static_cast<std::size_t>(g) % kEarly;
          if (early_grid[es] == g) {  // the peer's sample of this instant came first
            early_grid[es] = INT64_MIN;
            assemble(early[es]);
          }
        }
        if (!robot.healthy(sc.divergence_limit) || !tau_cmd.allFinite()) {
          diverged = true;
          divergence_reason = std::string(me) + " state or torque left the bounds at t=" + std::to_string(tk) + " s";
          if (hw && hw->failure() != HardwareFailure::kNone)
            divergence_reason = std::string("rig: ") + to_string(hw->failure()) + " at t=" + std::to_string(tk) + " s" +
                                (*hw->failure_detail() ? std::string(": ") + hw->failure_detail() : "");
        }
      }
      if (k == steps - 1) {
        out.stamp_ns = now_rt;
        fill(out.x, robot.X());
        fill(out.xdot, robot.Xdot());
        fill(out.force, robot.force());
        out.storage = own_terms;
        out.energy_in = supervision.energy_in();
        out.storage_count = session ? static_cast<std::uint8_t>(NodeSupervision::kTerms) : 0;
        if (session) publish_lateness.add(static_cast<double>(realtime_ns() - now_rt) * 1e-9);
        (void)state_writer->write(out);
        if (session && tick % report_every == 0) {
          report.seq = ++reports_sent;
          report.stamp_ns = now_rt;
          supervision.fill_report(report);
          (void)monitor_writer->write(report);
        }
      }
      if (session) robot.advance(tk, dt);
    }

    if (diverged) break;
    if (session && t >= sc.duration_s + tail_s) break;
    if (shutdown_seen && (leader || !session || t - shutdown_t >= o.shutdown_hold_s)) break;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  writer_stop.store(true, std::memory_order_release);
  writer.join();

  // ---- summary: teleop_sim's fields from the assembled rows, plus the node's own
  const double sim_time = std::clamp(t, 0.0, sc.duration_s);
  nlohmann::json j = summary.finish(sim_time, wall_s, diverged, divergence_reason);
  j["lambda_T_bar"] = sc.gains.lambda * (sc.delay_leader_to_follower_s + sc.delay_follower_to_leader_s);
  j["monitor"] = supervision.summary(transport::role_name(o.role));
  if (device_op != nullptr) {
    const input::CommandShaper& cs = device_op->shaper();
    j["input"] = {{"device", o.input},
                  {"samples", device_op->samples()},
                  {"connects", device_reader->connects()},
                  {"engagements", cs.engagements()},
                  {"losses", cs.losses()},
                  {"engaged_s", cs.engaged_s()},
                  {"silence_timeout_s", cs.config().silence_timeout_s},
                  {"final_state", input::to_string(cs.state())}};
  }
  const runtime::LoopStats& ls = loop.stats();
  nlohmann::json rej;
  const transport::RejectCounters& rc = state_reader->rejects();
  std::uint64_t total_rej = 0;
  for (std::size_t i = 0; i < transport::kRejectReasonCount; ++i) {
    const auto r = static_cast<transport::RejectReason>(i);
    rej[transport::to_string(r)] = rc.count(r);
    total_rej += rc.count(r);
  }
  for (std::size_t i = 0; i < kStreamRejectCount; ++i) {
    const auto r = static_cast<StreamReject>(i);
    rej[to_string(r)] = rej.value(to_string(r), std::uint64_t{0}) + stream.rejected(r);
    total_rej += stream.rejected(r);
  }
  rej["queue_full"] = rej.value("queue_full", std::uint64_t{0}) + arrival_drops.load();
  total_rej += arrival_drops.load();
  rej["total"] = total_rej;
  nlohmann::json ev = nlohmann::json::array();
  std::uint64_t holds = 0, resyncs = 0;
  for (std::size_t i = 0; i < n_events; ++i) {
    const ModeEvent& e = events[i];
    holds += e.to == GateMode::hold ? 1 : 0;
    resyncs += e.to == GateMode::resync ? 1 : 0;
    ev.push_back({{"t_s", e.t_s},
                  {"realtime_ns", e.rt_ns},
                  {"to", to_string(e.to)},
                  {"cause", to_string(e.cause)},
                  {"silence_ms", e.silence_s * 1e3}});
  }
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  auto playout_json = [&]() -> nlohmann::json {
    if (!playout) return nullptr;
    const delay::PlayoutCounters& pc = playout->counters();
    const delay::Histogram& ed = playout->effective_delay();
    return {{"tbar_s", playout->tbar_s()},
            {"received", pc.received},
            {"late", pc.late},
            {"discarded_late", pc.discarded_late},
            {"fresh", pc.fresh},
            {"held", pc.held},
            {"effective_delay_s",
             {{"count", ed.count()},
              {"p50", finite_or_null(ed.percentile(0.5))},
              {"p99", finite_or_null(ed.percentile(0.99))},
              {"max", finite_or_null(ed.max())}}}};
  };
  auto clock_json = [&]() -> nlohmann::json {
    nlohmann::json c = {{"sync", leader && o.clock_sync},
                        {"shift_s", static_cast<double>(g_clock.shift_ns()) * 1e-9},
                        {"offset_s", static_cast<double>(g_clock.offset_ns()) * 1e-9}};
    if (clock_server) c["answered"] = clock_server->answered();
    if (clock_probe.estimate) {
      c["uncertainty_s"] = clock_probe.estimate->uncertainty_s;
      c["round_trip_s"] = clock_probe.estimate->round_trip_s;
      c["exchanges"] = {{"requests", clock_probe.requests},
                        {"replies", clock_probe.replies},
                        {"rejected", clock_probe.rejected},
                        {"in_window", clock_probe.estimate->samples}};
      c["states_discarded_before_sync"] = clock_discarded;
    }
    return c;
  };
  j["node"] = {
      {"role", transport::role_name(o.role)},
      {"dds", o.dds},
      {"domain", o.domain},
      {"session_id", o.session_id},
      {"session",
       {{"epoch_realtime_ns", E},
        {"preroll_s", preroll_s(own_ann)},
        {"late_start_ms", late_start_s * 1e3},
        {"started", session},
        {"end_t_s", t},
        {"tail_s", tail_s}}},
      {"loop",
       {{"rate_hz", sc.control_rate_hz},
        {"ticks", ls.count()},
        {"jitter_us",
         {{"p50", ls.percentile_us(0.5)},
          {"p99", ls.percentile_us(0.99)},
          {"max", ls.max_us()},
          {"mean", ls.mean_us()}}},
        {"missed_deadlines", ls.missed()},
        {"overruns", ls.overruns()},
        {"caught_up_ticks", caught_up},
        {"missed_fraction",
         ls.count() ? static_cast<double>(ls.missed()) / static_cast<double>(ls.count() + ls.missed()) : 0.0}}},
      {"realtime",
       {{"fifo", rtr.fifo},
        {"mlock", rtr.memory_locked},
        {"pinned", rtr.pinned},
        {"timer_slack_1ns", rtr.timer_slack_set},
        {"problems", rtr.problems}}},
      {"rejects", rej},
      {"accepted", accepted},
      {"peer_streams", stream.streams()},
      {"incompatible_announces", incompatible_announces},
      {"one_way_delay_s",
       {{"count", one_way.count()},
        {"mean", finite_or_null(one_way.count() ? one_way.mean() : NAN)},
        {"min", finite_or_null(one_way.min())},
        {"p50", finite_or_null(one_way.percentile(0.5))},
        {"p99", finite_or_null(one_way.percentile(0.99))},
        {"max", finite_or_null(one_way.max())},
        {"configured_s", tbar_in}}},
      {"publish_lateness_s",
       {{"count", publish_lateness.count()},
        {"p50", finite_or_null(publish_lateness.percentile(0.5))},
        {"p99", finite_or_null(publish_lateness.percentile(0.99))},
        {"max", finite_or_null(publish_lateness.max())}}},
      {"holds", holds},
      {"resyncs", resyncs},
      {"hold_time_s", hold_time_s},
      {"max_tip_speed_m_s", {{"run", max_speed_run}, {"resync", max_speed_resync}}},
      {"resync_speed_limit_m_s", o.resync_speed_m_s},
      {"hold_timeout_s", o.hold_timeout_s},
      {"mode_changes", ev},
      {"mode_changes_dropped", events_dropped},
      {"rows",
       {{"written", rows_written},
        {"unassembled", rows_unassembled},
        {"dropped", rows_dropped},
        {"peer_first", rows_early}}},
      {"supervisor", supervision.applying()
                         ? "core/monitor Supervisor (applied: hold and re-coupling through the HoldGate's reference, "
                           "leader damping, lambda scheduler)"
                         : "core/monitor Supervisor observing only (--observe-only); HoldGate hold/resync"},
      {"monitor_reports", {{"sent", reports_sent}, {"peer_received", peer_reports}}},
      {"playout", playout_json()},
      {"clock", clock_json()},
  };
  if (hw) {
    const bridge::HardwareStatus& hs = hw->status();
    j["node"]["hardware"] = {{"link_ready", hs.link == bridge::LinkState::kReady},
                             {"fault_bits", hs.fault_bits},
                             {"duty_frames_sent", hs.duty_frames_sent},
                             {"mocap_latency_s", hs.mocap_latency_s},
                             {"estimate_rejected_frames", hw->estimate().rejected},
                             {"estimate_jump_frames", hw->estimate().jumps},
                             {"estimate_implausible", hw->estimate().implausible},
                             {"failure", to_string(hw->failure())},
                             {"failure_detail", hw->failure_detail()}};
    // Every count of the serial line and the motion-capture stream, with what it counts out of.
    const bridge::LinkStats& ls2 = hw->link_stats();
    const bridge::LinkTelemetry& tm = hw->telemetry();
    j["node"]["hardware"]["serial"] = {{"frames_received", ls2.frames_rx},
                                       {"crc_errors", ls2.crc_errors},
                                       {"framing_errors", ls2.framing_errors},
                                       {"parse_errors", ls2.parse_errors},
                                       {"nacks", ls2.nacks},
                                       {"hellos", ls2.hellos},
                                       {"unexpected_resets", ls2.unexpected_resets},
                                       {"unplugs", ls2.unplugs},
                                       {"write_timeouts", ls2.write_timeouts},
                                       {"board_crc_errors", tm.board_crc_errors},
                                       {"board_frame_errors", tm.board_frame_errors},
                                       {"board_reset_cause", hw->hello() ? hw->hello()->reset_cause : 0}};
    const bridge::NatNetStats& ns = hw->mocap_stats();
    j["node"]["hardware"]["mocap"] = {{"packets", ns.packets},
                                      {"frames", ns.frames},
                                      {"parse_errors", ns.parse_errors},
                                      {"frame_gaps", ns.frame_gaps},
                                      {"rehandshakes", ns.rehandshakes},
                                      {"version_changes", ns.version_changes},
                                      {"stream_version", hw->mocap_version()}};
  }
  std::string output_error;  // a log folder that could not be written (disk full) is an error, never silent
  if (!o.log_dir.empty()) {
    {
      std::ofstream f(o.log_dir + "/summary.json");
      f << j.dump(2) << "\n";
      f.close();
      if (!f) output_error = o.log_dir + "/summary.json: write failed (" + std::strerror(errno) + ")";
    }
    // Flight recorder: log.csv rows need the peer's sample of the same instant, so the last
    // Tbar before a divergence is missing there; the node's own history has it at full rate.
    if (diverged) write_own_history(o.log_dir + "/divergence.csv", history, dt);
    if (csv) {
      const std::string e = csv->close();  // flushed before gnuplot reads it
      if (!e.empty() && output_error.empty()) output_error = "log: " + e;
    }
    csv.reset();
    if (o.plots && sc.output.plots && !header.empty()) (void)sim::write_plots(o.log_dir, header, sc);
  }
  say("session " + std::string(session ? "ended" : "never started") + ": sync error rms " +
      std::to_string(j["sync_error_m"]["rms"].get<double>()) + " m, loop jitter p99 " +
      std::to_string(ls.percentile_us(0.99)) + " us, rejects " + std::to_string(total_rej) + ", holds " +
      std::to_string(holds) + (o.log_dir.empty() ? "" : ", written to " + o.log_dir));
  if (diverged) {
    err(divergence_reason);
    return kExitDiverged;
  }
  if (!output_error.empty()) {
    err(output_error);
    return kExitOutput;
  }
  return kExitOk;
}

}  // namespace teleop::node
