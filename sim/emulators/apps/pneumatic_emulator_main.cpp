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
#include "teleop/runtime/realtime.hpp"
#include "teleop/sim/emulators/fault_schedule.hpp"
#include "teleop/sim/emulators/natnet_server.hpp"
#include "teleop/sim/emulators/pcc_rig.hpp"
#include "teleop/sim/emulators/pneumatic_plant.hpp"
#include "teleop/sim/emulators/pty_board.hpp"
#include "teleop/sim/emulators/rig_geometry.hpp"
#include "teleop/sim/scenario.hpp"

namespace em = teleop::sim::emulators;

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Pneumatic-unit emulator: the board protocol (bridge/PROTOCOL.md) on a pseudo-terminal, with\n"
      "watchdog, faults, valve dead time, pressure lag and torque play, driving the PCC plant of a\n"
      "scenario's follower (--scenario, the HIL rig: docs/hil.md) or, without it, a first-order\n"
      "soft-plant stand-in; optionally a NatNet server streaming the plant's markers and rigid bodies."};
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
  app.add_option("--scenario", scenario_file,
                 "drive the follower's PCC truth plant of this scenario YAML (model, params, q0, integrator,\n"
                 "plant rate); dead time and pressure lag default to its follower.actuator block")
      ->check(CLI::ExistingFile);
  app.add_option("--link", link, "symlink to the pty slave the follower opens");
  auto* seg_opt = app.add_option("--segments", pc.segments, "segments (1..6; with --scenario: the model's)")
                      ->check(CLI::Range(1, 6));
  app.add_option("--boot-delay-ms", boot_delay_ms, "bootloader delay between port open and HELLO");
  auto* dead_opt = app.add_option("--dead-time-ms", dead_ms, "valve/tubing dead time (default 20, or the scenario's)");
  auto* ptau_opt = app.add_option("--pressure-tau-ms", ptau_ms,
                                  "compartment pressure time constant (default 80, or the scenario's)");
  app.add_option("--curvature-tau-ms", ctau_ms, "stand-in only: curvature response time constant");
  app.add_option("--hysteresis", pc.hysteresis_rad, "stand-in only: play-operator half width on curvature [rad]");
  app.add_option("--torque-play", torque_play, "with --scenario: play-operator half width on the torque [Nm]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--torque-a", pc.torque_a_nm, "steady torque at full supply, compartment A [Nm]");
  app.add_option("--torque-b", pc.torque_b_nm, "steady torque at full supply, compartment B [Nm]");
  auto* k_opt = app.add_option("--stiffness", pc.stiffness, "stand-in only: segment stiffness k [Nm/rad]");
  auto* len_opt = app.add_option("--segment-length", geo.segment_length_m,
                                 "segment length for the markers [m] (with --scenario: the model's)");
  app.add_flag("--natnet", natnet, "also run a NatNet server streaming the plant");
  app.add_option("--natnet-bind", nc.bind_address, "NatNet server address");
  app.add_option("--natnet-port", nc.command_port, "NatNet command port (0 = ephemeral)");
  app.add_option("--natnet-version", version,
                 "NatNet version streamed: 3.0, 3.1, 4.0 or 4.1 (docs/bridge.md); anything else exits with code 2");
  app.add_flag("--multicast", multicast, "stream to the multicast group instead of unicast clients");
  app.add_option("--rate", rate_hz, "frame rate [Hz]")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--noise", nc.noise_m, "marker position noise, std per axis [m]");
  app.add_option("--latency-ms", latency_ms, "exposure -> transmit latency");
  app.add_option("--dropout", nc.dropout, "probability a frame is dropped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--occlusion", nc.occlusion, "probability a marker is flagged occluded")->check(CLI::Range(0.0, 1.0));
  app.add_option("--fifo", fifo,
                 "SCHED_FIFO priority for the 1 kHz loop (0: normal scheduling). A starved emulator stalls the\n"
                 "board's clock and trips its 200 ms host-silence watchdog; hardware does not get starved")
      ->check(CLI::Range(0, 99));
  app.add_option("--duration-s", duration_s, "stop after this long (0 = until SIGINT/SIGTERM)");
  app.add_option("--step-response-csv", step_csv, "write offline step responses for teleop_calibrate and exit");
  app.add_option("--csv-noise", csv_noise, "curvature noise added to the step-response CSV [rad]");
  app.add_option("--hold-s", hold_s, "how long each step is held before sampling [s]");
  app.add_option("--fault", fault_texts, std::string("KIND@T_S[:ARG]: ") + em::fault_help())
      ->type_name("KIND@T_S[:ARG]");
  app.add_option("--fault-clock", fault_clock,
                 "what --fault times count from: host (the host's first valid frame, default) or start")
      ->check(CLI::IsMember({"host", "start"}));
  app.add_option("--fault-seed", fault_seed, "seed of serial_corrupt's bit flips (same seed, same flips)");
  CLI11_PARSE(app, argc, argv);
  const auto natnet_version = em::app::natnet_version_arg("teleop_pneumatic_emulator", version);
  if (!natnet_version) return em::app::kUsageExit;
  std::vector<em::Fault> fault_list;
  for (const auto& text : fault_texts) {
    std::string why;
    const auto f = em::parse_fault(text, why);
    if (!f) {
      std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", why.c_str());
      return em::app::kUsageExit;
    }
    if (f->kind == em::FaultKind::kNatNetVersion && !natnet) {
      std::fprintf(stderr, "teleop_pneumatic_emulator: --fault '%s': needs --natnet\n", text.c_str());
      return em::app::kUsageExit;
    }
    fault_list.push_back(*f);
  }

  try {
    std::optional<teleop::sim::Scenario> sc;
    if (!scenario_file.empty()) {
      sc = teleop::sim::load_scenario(scenario_file);
      const auto& act = sc->follower.actuator;
      // One description of the pneumatics: the lag and dead time the scenario's simulated
      // actuator has are the emulated valves' (docs/hil.md), unless overridden here.
      if (act.enabled && dead_opt->count() == 0) dead_ms = act.dead_time_s * 1e3;
      if (act.enabled && act.time_constant_s > 0 && ptau_opt->count() == 0) ptau_ms = act.time_constant_s * 1e3;
      if (k_opt->count() > 0)
        throw std::runtime_error("--stiffness: the scenario's true k is the plant's; drop the flag");
    }
    pc.dead_time_s = dead_ms * 1e-3;
    pc.pressure_tau_s = ptau_ms * 1e-3;
    pc.curvature_tau_s = ctau_ms * 1e-3;

    AnyPlant plant{em::PneumaticPlant(pc)};
    std::string what = "first-order stand-in";
    if (sc) {
      em::PneumaticValvesConfig vc;
      vc.supply_kpa = pc.supply_kpa;
      vc.dead_time_s = pc.dead_time_s;
      vc.pressure_tau_s = pc.pressure_tau_s;
      vc.valve_shape = pc.valve_shape;
      vc.torque_a_nm = pc.torque_a_nm;
      vc.torque_b_nm = pc.torque_b_nm;
      vc.torque_play_nm = torque_play;
      em::PccRig rig(*sc, vc);
      const int n = static_cast<int>(rig.dof());
      if (seg_opt->count() > 0 && pc.segments != n)
        throw std::runtime_error("--segments " + std::to_string(pc.segments) + ": the scenario's follower has " +
                                 std::to_string(n));
      if (len_opt->count() > 0 && std::abs(geo.segment_length_m - rig.segment_length_m()) > 1e-6)
        throw std::runtime_error("--segment-length: the scenario's segments are " +
                                 std::to_string(rig.segment_length_m()) + " m");
      pc.segments = n;
      geo.segment_length_m = rig.segment_length_m();
      what = "PCC plant of " + scenario_file + " (" + std::string(rig.plant().model().name()) +
             ", k = " + std::to_string(true_stiffness(rig)) + " Nm/rad: fit with teleop_calibrate -k " +
             std::to_string(true_stiffness(rig)) + ")";
      plant.p.emplace<em::PccRig>(std::move(rig));
    }
    if (!step_csv.empty()) return write_step_csv(step_csv, plant, pc.segments, what, csv_noise, hold_s);

    for (const auto& f : fault_list) {
      // Checked against the rig that now exists: an index past it would inject nothing.
      if (f.kind == em::FaultKind::kValveStuck && f.segment >= pc.segments)
        throw std::invalid_argument("--fault valve_stuck: segment " + std::to_string(f.segment) + ", the rig has " +
                                    std::to_string(pc.segments) + " (0.." + std::to_string(pc.segments - 1) + ")");
      if (f.kind == em::FaultKind::kMarkerSwap && std::max(f.marker_a, f.marker_b) >= 2 * (pc.segments + 1))
        throw std::invalid_argument("--fault marker_swap: the rig streams " + std::to_string(2 * (pc.segments + 1)) +
                                    " labelled markers (indices 0.." + std::to_string(2 * pc.segments + 1) + ")");
    }
    em::FaultSchedule faults(fault_list);
    const bool fault_from_start = fault_clock == "start";
    FaultState fs;
    std::array<std::uint16_t, TPU_CHANNELS> duty{};  // what the valves get: the board's outputs, unless stuck
    em::PtyBoard board(em::PtyBoardConfig{link, boot_delay_ms});
    std::optional<em::NatNetServer> server;
    if (natnet) {
      nc.version = *natnet_version;
      nc.model_definitions = em::rig_model_definitions(geo, pc.segments + 1);
      nc.multicast = multicast;
      nc.latency_s = latency_ms * 1e-3;
      server.emplace(nc);
    }
    std::printf(
        "pneumatic emulator: %s -> %s%s; plant: %s; dead time %.0f ms, pressure lag %.0f ms, "
        "torque A %.2f / B %.2f Nm\n",
        link.c_str(), board.slave_path().c_str(),
        server ? (", NatNet on " + nc.bind_address + ":" + std::to_string(server->command_port())).c_str() : "",
        what.c_str(), dead_ms, ptau_ms, pc.torque_a_nm, pc.torque_b_nm);
    std::fflush(stdout);
    em::app::install_signals();
    teleop::runtime::RealtimeOptions rto;
    rto.fifo_priority = fifo;
    const auto rtr = teleop::runtime::apply_realtime(rto);
    if (!rtr.problems.empty()) std::fprintf(stderr, "teleop_pneumatic_emulator: warning: %s\n", rtr.problems.c_str());

    const auto t0 = std::chrono::steady_clock::now();
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    const double frame_period = 1.0 / rate_hz;
    double next_frame = 0;
    teleop::bridge::natnet::FrameOfData frame;
    // Real-time evidence, printed at exit: plant step cost and how late the loop woke.
    double step_sum_us = 0, step_max_us = 0, late_max_ms = 0;
    std::uint64_t late_ticks = 0, ticks = 0;
    for (; !em::app::g_stop; ++ticks) {
      const auto now = std::chrono::steady_clock::now();
      const double t = std::chrono::duration<double>(now - t0).count();
      if (duration_s > 0 && t >= duration_s) break;
      const double late_ms = (t - static_cast<double>(ticks) * 1e-3) * 1e3;
      // One plant millisecond per loop tick; a tick that wakes late still advances 1 ms, so a
      // lagging loop shows up here rather than as a silently slower plant.
      if (late_ms > 1.0) ++late_ticks;
      late_max_ms = std::max(late_max_ms, late_ms);
      if (!faults.empty() && (fault_from_start || board.host_seen())) {
        const double anchor = fault_from_start ? 0.0 : board.host_seen_ms() * 1e-3;
        for (const em::Fault& f : faults.due(t - anchor)) {
          switch (f.kind) {
            case em::FaultKind::kBoardReset:
              board.reset(static_cast<std::uint32_t>(t * 1000.0), f.reset_cause);
              break;
            case em::FaultKind::kValveStuck: {
              const auto* cd = board.board().channel_duty;
              const int a = 2 * f.segment;
              fs.stuck_channel = f.compartment >= 0 ? a + f.compartment : (cd[a + 1] > cd[a] ? a + 1 : a);
              fs.stuck_duty = cd[fs.stuck_channel];
              break;
            }
            case em::FaultKind::kSerialCorrupt:
              board.corrupt(f.probability, fault_seed);
              break;
            case em::FaultKind::kMocapDrop:
              fs.drop_until_s = t + f.duration_s;
              break;
            case em::FaultKind::kMarkerSwap:
              fs.swap_a = f.marker_a;
              fs.swap_b = f.marker_b;
              break;
            case em::FaultKind::kNatNetVersion:
              if (server) server->set_stream_version(f.version);
              break;
          }
          // A rare event, not the tick's work: stdout's buffer exists already, so no allocation.
          std::printf("fault %s fired at t=%.3f s after the %s (emulator t=%.3f s, realtime_ns %lld)",
                      em::to_string(f.kind), t - anchor, fault_from_start ? "start" : "host's first frame", t,
                      static_cast<long long>(realtime_ns()));
          if (f.kind == em::FaultKind::kValveStuck)
            std::printf(": segment %d compartment %c stuck at duty %.4f", fs.stuck_channel / 2,
                        fs.stuck_channel % 2 ? 'b' : 'a', fs.stuck_duty * 1e-4);
          std::printf("\n");
          std::fflush(stdout);
        }
      }
      std::copy(std::begin(board.board().channel_duty), std::end(board.board().channel_duty), duty.begin());
      if (fs.stuck_channel >= 0) duty[static_cast<std::size_t>(fs.stuck_channel)] = fs.stuck_duty;
      const auto s0 = std::chrono::steady_clock::now();
      plant.step(duty);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - s0).count();
      step_sum_us += us;
      step_max_us = std::max(step_max_us, us);
      for (std::size_t c = 0; c < plant.pressure_kpa().size(); ++c)
        board.board().pressure[c] = static_cast<std::uint16_t>(plant.pressure_kpa()[c] * 10.0 + 0.5);
      board.step(static_cast<std::uint32_t>(t * 1000.0));
      if (server) {
        // The camera exposes at the plant state's own instant, not the wall clock's: after a
        // host stall the loop catches up in a burst of ticks, and wall-clock stamps would put a
        // millisecond of motion between frames microseconds apart (a velocity spike for the
        // estimator that no camera makes). Late frames then arrive late, as over a slow network.
        const double t_plant = static_cast<double>(ticks) * 1e-3;
        if (t_plant >= next_frame) {
          if (t < fs.drop_until_s) {
            server->skip_frame();
          } else {
            em::planar_frame(geo, plant.curvature(), frame);
            if (fs.swap_a >= 0 && std::max(fs.swap_a, fs.swap_b) < frame.labeled_marker_count)
              std::swap(frame.labeled_markers[static_cast<std::size_t>(fs.swap_a)].id,
                        frame.labeled_markers[static_cast<std::size_t>(fs.swap_b)].id);
            server->publish(frame, t0 + std::chrono::milliseconds(ticks));
          }
          next_frame += frame_period;
        }
        server->service(now);
      }
      em::app::sleep_until(next, 1000000L);
    }
    std::printf(
        "pneumatic emulator: %llu ticks, plant step mean %.1f us, max %.1f us; %llu ticks woke > 1 ms "
        "behind schedule (worst %.1f ms)\n",
        static_cast<unsigned long long>(ticks), ticks ? step_sum_us / static_cast<double>(ticks) : 0.0, step_max_us,
        static_cast<unsigned long long>(late_ticks), late_max_ms);
    if (board.corruptor().armed())
      std::printf("pneumatic emulator: serial_corrupt flipped %llu of %llu bytes (both directions)\n",
                  static_cast<unsigned long long>(board.corruptor().bytes_flipped()),
                  static_cast<unsigned long long>(board.corruptor().bytes_seen()));
  } catch (const std::invalid_argument& e) {  // an option that does not fit the rig (e.g. --fault)
    std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", e.what());
    return em::app::kUsageExit;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
