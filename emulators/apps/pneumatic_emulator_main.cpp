// teleop_pneumatic_emulator: the pneumatic unit on a pty (the firmware's board logic), driving
// the scenario's PCC plant (--scenario, the HIL rig) or a first-order stand-in, optionally
// streaming the plant's markers as a NatNet server. The follower runs against it exactly as
// against the rig: --serial <link> --natnet 127.0.0.1.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <variant>

#include "common.hpp"
#include "teleop/emulators/fault_schedule.hpp"
#include "teleop/emulators/natnet_server.hpp"
#include "teleop/emulators/pcc_rig.hpp"
#include "teleop/emulators/pneumatic_plant.hpp"
#include "teleop/emulators/pty_board.hpp"
#include "teleop/emulators/rig_geometry.hpp"
#include "teleop/runtime/realtime.hpp"
#include "teleop/sim/scenario.hpp"

namespace em = teleop::emulators;

namespace {

// The two plants behind the board, behind one face: step with the duties, read curvature.
struct AnyPlant {
  std::variant<em::PneumaticPlant, em::PccRig> p;
  void step(std::span<const std::uint16_t> duty) {
    if (auto* s = std::get_if<em::PneumaticPlant>(&p))
      s->step(1e-3, duty);
    else
      std::get<em::PccRig>(p).step(duty);
  }
  void reset() {
    if (auto* s = std::get_if<em::PneumaticPlant>(&p))
      s->reset();
    else
      std::get<em::PccRig>(p).reset();
  }
  [[nodiscard]] std::span<const double> curvature() const {
    if (const auto* s = std::get_if<em::PneumaticPlant>(&p)) return s->curvature();
    return std::get<em::PccRig>(p).curvature();
  }
  [[nodiscard]] const std::vector<double>& pressure_kpa() const {
    if (const auto* s = std::get_if<em::PneumaticPlant>(&p)) return s->pressure_kpa();
    return std::get<em::PccRig>(p).pressure_kpa();
  }
};

// Offline step responses for tools/teleop_calibrate: hold each duty, record steady curvature.
int write_step_csv(const std::string& path, AnyPlant& plant, int segments, const std::string& what, double noise_rad,
                   double hold_s) {
  std::ofstream out(path);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    return 1;
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, noise_rad);
  out << "# steady curvature under constant duty, teleop_pneumatic_emulator " << what << "\n";
  out << "segment,compartment,duty,curvature\n";
  std::vector<std::uint16_t> duty(static_cast<std::size_t>(2 * segments));
  const auto ticks = static_cast<long>(std::lround(hold_s * 1000.0));
  for (int seg = 0; seg < segments; ++seg) {
    for (int comp = 0; comp < 2; ++comp) {
      for (int k = 0; k <= 10; ++k) {
        plant.reset();
        std::fill(duty.begin(), duty.end(), 0);
        duty[static_cast<std::size_t>(2 * seg + comp)] = static_cast<std::uint16_t>(k * 1000);
        for (long t = 0; t < ticks; ++t) plant.step(duty);
        out << seg << ',' << (comp == 0 ? 'a' : 'b') << ',' << k / 10.0 << ','
            << plant.curvature()[static_cast<std::size_t>(seg)] + noise(rng) << '\n';
      }
    }
  }
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

// What the injected faults have done so far; the loop reads it each tick (no allocation).
struct FaultState {
  int stuck_channel = -1;  // valve_stuck: board channel 2 seg + compartment
  std::uint16_t stuck_duty = 0;
  double drop_until_s = -1;      // mocap_drop: no frames while t < this (emulator time)
  int swap_a = -1, swap_b = -1;  // marker_swap: labelled-marker indices
};

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// The scenario follower's true stiffness k (the parameter named "k"), for the calibration hint.
double true_stiffness(const em::PccRig& rig) {
  const auto names = rig.plant().model().param_names();
  const auto theta = rig.plant().model().params();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == "k") return theta[static_cast<Eigen::Index>(i)];
  return 1.0;
}

// Everything the command line sets, and which options were given (a scenario's defaults yield to them).
struct Options {
  std::string link = "/tmp/teleop_pneumatic";
  std::uint32_t boot_delay_ms = 300;
  em::PneumaticPlantConfig pc;
  double dead_ms = 20, ptau_ms = 80, ctau_ms = 250;
  bool natnet = false, multicast = false;
  em::NatNetServerConfig nc;
  std::string version = "4.1";
  double rate_hz = 120, latency_ms = 4, duration_s = 0;
  em::RigGeometry geo;
  std::string step_csv, scenario_file;
  double torque_play = 0.01;
  int fifo = 0;
  double csv_noise = 0.002, hold_s = 3.0;
  std::vector<std::string> fault_texts;
  std::string fault_clock = "host";
  std::uint64_t fault_seed = 1;
  CLI::Option *seg_opt = nullptr, *dead_opt = nullptr, *ptau_opt = nullptr, *k_opt = nullptr, *len_opt = nullptr;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--scenario", o.scenario_file,
                 "drive the follower's PCC truth plant of this scenario YAML (model, params, q0, integrator,\n"
                 "plant rate); dead time and pressure lag default to its follower.actuator block")
      ->check(CLI::ExistingFile);
  app.add_option("--link", o.link, "symlink to the pty slave the follower opens");
  o.seg_opt = app.add_option("--segments", o.pc.segments, "segments (1..6; with --scenario: the model's)")
                  ->check(CLI::Range(1, 6));
  app.add_option("--boot-delay-ms", o.boot_delay_ms, "bootloader delay between port open and HELLO");
  o.dead_opt = app.add_option("--dead-time-ms", o.dead_ms, "valve/tubing dead time (default 20, or the scenario's)");
  o.ptau_opt = app.add_option("--pressure-tau-ms", o.ptau_ms,
                              "compartment pressure time constant (default 80, or the scenario's)");
  app.add_option("--curvature-tau-ms", o.ctau_ms, "stand-in only: curvature response time constant");
  app.add_option("--hysteresis", o.pc.hysteresis_rad, "stand-in only: play-operator half width on curvature [rad]");
  app.add_option("--torque-play", o.torque_play, "with --scenario: play-operator half width on the torque [Nm]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--torque-a", o.pc.torque_a_nm, "steady torque at full supply, compartment A [Nm]");
  app.add_option("--torque-b", o.pc.torque_b_nm, "steady torque at full supply, compartment B [Nm]");
  o.k_opt = app.add_option("--stiffness", o.pc.stiffness, "stand-in only: segment stiffness k [Nm/rad]");
  o.len_opt = app.add_option("--segment-length", o.geo.segment_length_m,
                             "segment length for the markers [m] (with --scenario: the model's)");
  app.add_flag("--natnet", o.natnet, "also run a NatNet server streaming the plant");
  app.add_option("--natnet-bind", o.nc.bind_address, "NatNet server address");
  app.add_option("--natnet-port", o.nc.command_port, "NatNet command port (0 = ephemeral)");
  app.add_option("--natnet-version", o.version,
                 "NatNet version streamed: 3.0, 3.1, 4.0 or 4.1 (docs/bridge.md); anything else exits with code 2");
  app.add_flag("--multicast", o.multicast, "stream to the multicast group instead of unicast clients");
  app.add_option("--rate", o.rate_hz, "frame rate [Hz]")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--noise", o.nc.noise_m, "marker position noise, std per axis [m]");
  app.add_option("--latency-ms", o.latency_ms, "exposure -> transmit latency");
  app.add_option("--dropout", o.nc.dropout, "probability a frame is dropped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--occlusion", o.nc.occlusion, "probability a marker is flagged occluded")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--fifo", o.fifo,
                 "SCHED_FIFO priority for the 1 kHz loop (0: normal scheduling). A starved emulator stalls the\n"
                 "board's clock and trips its 200 ms host-silence watchdog; hardware does not get starved")
      ->check(CLI::Range(0, 99));
  app.add_option("--duration-s", o.duration_s, "stop after this long (0 = until SIGINT/SIGTERM)");
  app.add_option("--step-response-csv", o.step_csv, "write offline step responses for teleop_calibrate and exit");
  app.add_option("--csv-noise", o.csv_noise, "curvature noise added to the step-response CSV [rad]");
  app.add_option("--hold-s", o.hold_s, "how long each step is held before sampling [s]");
  app.add_option("--fault", o.fault_texts, std::string("KIND@T_S[:ARG]: ") + em::fault_help())
      ->type_name("KIND@T_S[:ARG]");
  app.add_option("--fault-clock", o.fault_clock,
                 "what --fault times count from: host (the host's first valid frame, default) or start")
      ->check(CLI::IsMember({"host", "start"}));
  app.add_option("--fault-seed", o.fault_seed, "seed of serial_corrupt's bit flips (same seed, same flips)");
}

// --fault texts -> faults; false (the reason on stderr) for one that does not parse or fit.
bool parse_faults(const Options& o, std::vector<em::Fault>& out) {
  for (const auto& text : o.fault_texts) {
    std::string why;
    const auto f = em::parse_fault(text, why);
    if (!f) {
      std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", why.c_str());
      return false;
    }
    if (f->kind == em::FaultKind::kNatNetVersion && !o.natnet) {
      std::fprintf(stderr, "teleop_pneumatic_emulator: --fault '%s': needs --natnet\n", text.c_str());
      return false;
    }
    out.push_back(*f);
  }
  return true;
}

// The plant behind the board: the scenario's PCC rig, or the stand-in; `what` describes it.
// Throws std::runtime_error for an option that contradicts the scenario.
AnyPlant make_plant(Options& o, std::string& what) {
  em::PneumaticPlantConfig& pc = o.pc;
  std::optional<teleop::sim::Scenario> sc;
  if (!o.scenario_file.empty()) {
    sc = teleop::sim::load_scenario(o.scenario_file);
    const auto& act = sc->follower.actuator;
    // One description of the pneumatics: the lag and dead time the scenario's simulated
    // actuator has are the emulated valves' (docs/hil.md), unless overridden here.
    if (act.enabled && o.dead_opt->count() == 0) o.dead_ms = act.dead_time_s * 1e3;
    if (act.enabled && act.time_constant_s > 0 && o.ptau_opt->count() == 0) o.ptau_ms = act.time_constant_s * 1e3;
    if (o.k_opt->count() > 0)
      throw std::runtime_error("--stiffness: the scenario's true k is the plant's; drop the flag");
  }
  pc.dead_time_s = o.dead_ms * 1e-3;
  pc.pressure_tau_s = o.ptau_ms * 1e-3;
  pc.curvature_tau_s = o.ctau_ms * 1e-3;
  AnyPlant plant{em::PneumaticPlant(pc)};
  what = "first-order stand-in";
  if (!sc) return plant;
  em::PneumaticValvesConfig vc;
  vc.supply_kpa = pc.supply_kpa;
  vc.dead_time_s = pc.dead_time_s;
  vc.pressure_tau_s = pc.pressure_tau_s;
  vc.valve_shape = pc.valve_shape;
  vc.torque_a_nm = pc.torque_a_nm;
  vc.torque_b_nm = pc.torque_b_nm;
  vc.torque_play_nm = o.torque_play;
  em::PccRig rig(*sc, vc);
  const int n = static_cast<int>(rig.dof());
  if (o.seg_opt->count() > 0 && pc.segments != n)
    throw std::runtime_error("--segments " + std::to_string(pc.segments) + ": the scenario's follower has " +
                             std::to_string(n));
  if (o.len_opt->count() > 0 && std::abs(o.geo.segment_length_m - rig.segment_length_m()) > 1e-6)
    throw std::runtime_error("--segment-length: the scenario's segments are " + std::to_string(rig.segment_length_m()) +
                             " m");
  pc.segments = n;
  o.geo.segment_length_m = rig.segment_length_m();
  what = "PCC plant of " + o.scenario_file + " (" + std::string(rig.plant().model().name()) +
         ", k = " + std::to_string(true_stiffness(rig)) + " Nm/rad: fit with teleop_calibrate -k " +
         std::to_string(true_stiffness(rig)) + ")";
  plant.p.emplace<em::PccRig>(std::move(rig));
  return plant;
}

// Checked against the rig that now exists: an index past it would inject nothing.
void check_faults(const std::vector<em::Fault>& faults, int segments) {
  for (const auto& f : faults) {
    if (f.kind == em::FaultKind::kValveStuck && f.segment >= segments)
      throw std::invalid_argument("--fault valve_stuck: segment " + std::to_string(f.segment) + ", the rig has " +
                                  std::to_string(segments) + " (0.." + std::to_string(segments - 1) + ")");
    if (f.kind == em::FaultKind::kMarkerSwap && std::max(f.marker_a, f.marker_b) >= 2 * (segments + 1))
      throw std::invalid_argument("--fault marker_swap: the rig streams " + std::to_string(2 * (segments + 1)) +
                                  " labelled markers (indices 0.." + std::to_string(2 * segments + 1) + ")");
  }
}

// The emulator's 1 kHz loop and what it drives: board, plant, NatNet server, injected faults.
class Emulator {
 public:
  Emulator(Options& o, AnyPlant& plant, const std::vector<em::Fault>& faults, std::string what)
      : o_(o),
        plant_(plant),
        faults_(faults),
        board_(em::PtyBoardConfig{o.link, o.boot_delay_ms}),
        what_(std::move(what)) {}
  void open_server(const teleop::bridge::natnet::Version& v);
  void run();

 private:
  void fire(const em::Fault& f, double t, double anchor);
  void stream_frame(double t, std::uint64_t tick, std::chrono::steady_clock::time_point now);
  void report(std::uint64_t ticks) const;

  Options& o_;
  AnyPlant& plant_;
  em::FaultSchedule faults_;
  FaultState fs_;
  em::PtyBoard board_;
  std::optional<em::NatNetServer> server_;
  std::string what_;  // the plant, for the start-up line
  std::chrono::steady_clock::time_point t0_;
  double next_frame_ = 0;
  teleop::bridge::natnet::FrameOfData frame_;
  // Real-time evidence, printed at exit: plant step cost and how late the loop woke.
  double step_sum_us_ = 0, step_max_us_ = 0, late_max_ms_ = 0;
  std::uint64_t late_ticks_ = 0;
};

void Emulator::open_server(const teleop::bridge::natnet::Version& v) {
  em::NatNetServerConfig nc = o_.nc;
  nc.version = v;
  nc.model_definitions = em::rig_model_definitions(o_.geo, o_.pc.segments + 1);
  nc.multicast = o_.multicast;
  nc.latency_s = o_.latency_ms * 1e-3;
  server_.emplace(nc);
}

void Emulator::fire(const em::Fault& f, double t, double anchor) {
  switch (f.kind) {
    case em::FaultKind::kBoardReset:
      board_.reset(static_cast<std::uint32_t>(t * 1000.0), f.reset_cause);
      break;
    case em::FaultKind::kValveStuck: {
      const auto* cd = board_.board().channel_duty;
      const int a = 2 * f.segment;
      fs_.stuck_channel = f.compartment >= 0 ? a + f.compartment : (cd[a + 1] > cd[a] ? a + 1 : a);
      fs_.stuck_duty = cd[fs_.stuck_channel];
      break;
    }
    case em::FaultKind::kSerialCorrupt:
      board_.corrupt(f.probability, o_.fault_seed);
      break;
    case em::FaultKind::kMocapDrop:
      fs_.drop_until_s = t + f.duration_s;
      break;
    case em::FaultKind::kMarkerSwap:
      fs_.swap_a = f.marker_a;
      fs_.swap_b = f.marker_b;
      break;
    case em::FaultKind::kNatNetVersion:
      if (server_) server_->set_stream_version(f.version);
      break;
  }
  // A rare event, not the tick's work: stdout's buffer exists already, so no allocation.
  const bool from_start = o_.fault_clock == "start";
  std::printf("fault %s fired at t=%.3f s after the %s (emulator t=%.3f s, realtime_ns %lld)", em::to_string(f.kind),
              t - anchor, from_start ? "start" : "host's first frame", t, static_cast<long long>(realtime_ns()));
  if (f.kind == em::FaultKind::kValveStuck)
    std::printf(": segment %d compartment %c stuck at duty %.4f", fs_.stuck_channel / 2,
                fs_.stuck_channel % 2 ? 'b' : 'a', fs_.stuck_duty * 1e-4);
  std::printf("\n");
  std::fflush(stdout);
}

// The camera exposes at the plant state's own instant, not the wall clock's: after a host stall
// the loop catches up in a burst of ticks, and wall-clock stamps would put a millisecond of
// motion between frames microseconds apart (a velocity spike for the estimator that no camera
// makes). Late frames then arrive late, as over a slow network.
void Emulator::stream_frame(double t, std::uint64_t tick, std::chrono::steady_clock::time_point now) {
  const double t_plant = static_cast<double>(tick) * 1e-3;
  if (t_plant >= next_frame_) {
    if (t < fs_.drop_until_s) {
      server_->skip_frame();
    } else {
      em::planar_frame(o_.geo, plant_.curvature(), frame_);
      if (fs_.swap_a >= 0 && std::max(fs_.swap_a, fs_.swap_b) < frame_.labeled_marker_count)
        std::swap(frame_.labeled_markers[static_cast<std::size_t>(fs_.swap_a)].id,
                  frame_.labeled_markers[static_cast<std::size_t>(fs_.swap_b)].id);
      server_->publish(frame_, t0_ + std::chrono::milliseconds(tick));
    }
    next_frame_ += 1.0 / o_.rate_hz;
  }
  server_->service(now);
}

void Emulator::run() {
  std::printf(
      "pneumatic emulator: %s -> %s%s; plant: %s; dead time %.0f ms, pressure lag %.0f ms, "
      "torque A %.2f / B %.2f Nm\n",
      o_.link.c_str(), board_.slave_path().c_str(),
      server_ ? (", NatNet on " + o_.nc.bind_address + ":" + std::to_string(server_->command_port())).c_str() : "",
      what_.c_str(), o_.dead_ms, o_.ptau_ms, o_.pc.torque_a_nm, o_.pc.torque_b_nm);
  std::fflush(stdout);
  em::app::install_signals();
  teleop::runtime::RealtimeOptions rto;
  rto.fifo_priority = o_.fifo;
  const auto rtr = teleop::runtime::apply_realtime(rto);
  if (!rtr.problems.empty()) std::fprintf(stderr, "teleop_pneumatic_emulator: warning: %s\n", rtr.problems.c_str());
  const bool fault_from_start = o_.fault_clock == "start";
  std::array<std::uint16_t, TPU_CHANNELS> duty{};  // what the valves get: the board's outputs, unless stuck
  t0_ = std::chrono::steady_clock::now();
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  std::uint64_t ticks = 0;
  for (; !em::app::g_stop; ++ticks) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - t0_).count();
    if (o_.duration_s > 0 && t >= o_.duration_s) break;
    const double late_ms = (t - static_cast<double>(ticks) * 1e-3) * 1e3;
    // One plant millisecond per loop tick; a tick that wakes late still advances 1 ms, so a
    // lagging loop shows up here rather than as a silently slower plant.
    if (late_ms > 1.0) ++late_ticks_;
    late_max_ms_ = std::max(late_max_ms_, late_ms);
    if (!faults_.empty() && (fault_from_start || board_.host_seen())) {
      const double anchor = fault_from_start ? 0.0 : board_.host_seen_ms() * 1e-3;
      for (const em::Fault& f : faults_.due(t - anchor)) fire(f, t, anchor);
    }
    std::copy(std::begin(board_.board().channel_duty), std::end(board_.board().channel_duty), duty.begin());
    if (fs_.stuck_channel >= 0) duty[static_cast<std::size_t>(fs_.stuck_channel)] = fs_.stuck_duty;
    const auto s0 = std::chrono::steady_clock::now();
    plant_.step(duty);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - s0).count();
    step_sum_us_ += us;
    step_max_us_ = std::max(step_max_us_, us);
    for (std::size_t c = 0; c < plant_.pressure_kpa().size(); ++c)
      board_.board().pressure[c] = static_cast<std::uint16_t>(plant_.pressure_kpa()[c] * 10.0 + 0.5);
    board_.step(static_cast<std::uint32_t>(t * 1000.0));
    if (server_) stream_frame(t, ticks, now);
    em::app::sleep_until(next, 1000000L);
  }
  report(ticks);
}

void Emulator::report(std::uint64_t ticks) const {
  std::printf(
      "pneumatic emulator: %llu ticks, plant step mean %.1f us, max %.1f us; %llu ticks woke > 1 ms "
      "behind schedule (worst %.1f ms)\n",
      static_cast<unsigned long long>(ticks), ticks ? step_sum_us_ / static_cast<double>(ticks) : 0.0, step_max_us_,
      static_cast<unsigned long long>(late_ticks_), late_max_ms_);
  if (board_.corruptor().armed())
    std::printf("pneumatic emulator: serial_corrupt flipped %llu of %llu bytes (both directions)\n",
                static_cast<unsigned long long>(board_.corruptor().bytes_flipped()),
                static_cast<unsigned long long>(board_.corruptor().bytes_seen()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Pneumatic-unit emulator: the board protocol (bridge/PROTOCOL.md) on a pseudo-terminal, with\n"
      "watchdog, faults, valve dead time, pressure lag and torque play, driving the PCC plant of a\n"
      "scenario's follower (--scenario, the HIL rig: docs/hil.md) or, without it, a first-order\n"
      "soft-plant stand-in; optionally a NatNet server streaming the plant's markers and rigid bodies."};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  const auto natnet_version = em::app::natnet_version_arg("teleop_pneumatic_emulator", o.version);
  if (!natnet_version) return em::app::kUsageExit;
  std::vector<em::Fault> faults;
  if (!parse_faults(o, faults)) return em::app::kUsageExit;
  try {
    std::string what;
    AnyPlant plant = make_plant(o, what);
    if (!o.step_csv.empty()) return write_step_csv(o.step_csv, plant, o.pc.segments, what, o.csv_noise, o.hold_s);
    check_faults(faults, o.pc.segments);
    Emulator emu(o, plant, faults, what);
    if (o.natnet) emu.open_server(*natnet_version);
    emu.run();
  } catch (const std::invalid_argument& e) {  // an option that does not fit the rig (e.g. --fault)
    std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", e.what());
    return em::app::kUsageExit;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
