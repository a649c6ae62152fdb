// teleop_pneumatic_emulator: the pneumatic unit on a pty (the firmware's board logic), driving
// a stand-in soft plant, optionally streaming the plant's markers as a NatNet server. The
// follower runs against it exactly as against the rig: --serial <link> --natnet 127.0.0.1.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>

#include "common.hpp"
#include "teleop/sim/emulators/natnet_server.hpp"
#include "teleop/sim/emulators/pneumatic_plant.hpp"
#include "teleop/sim/emulators/pty_board.hpp"
#include "teleop/sim/emulators/rig_geometry.hpp"

namespace em = teleop::sim::emulators;

namespace {

// Offline step responses for tools/teleop_calibrate: hold each duty, record steady curvature.
int write_step_csv(const std::string& path, em::PneumaticPlantConfig pc, double noise_rad, double hold_s) {
  std::ofstream out(path);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    return 1;
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, noise_rad);
  out << "# steady curvature under constant duty, teleop_pneumatic_emulator plant\n";
  out << "segment,compartment,duty,curvature\n";
  em::PneumaticPlant plant(pc);
  std::vector<std::uint16_t> duty(static_cast<std::size_t>(2 * pc.segments));
  for (int seg = 0; seg < pc.segments; ++seg) {
    for (int comp = 0; comp < 2; ++comp) {
      for (int k = 0; k <= 10; ++k) {
        plant.reset();
        std::fill(duty.begin(), duty.end(), 0);
        duty[static_cast<std::size_t>(2 * seg + comp)] = static_cast<std::uint16_t>(k * 1000);
        plant.step(hold_s, duty);
        out << seg << ',' << (comp == 0 ? 'a' : 'b') << ',' << k / 10.0 << ','
            << plant.curvature()[static_cast<std::size_t>(seg)] + noise(rng) << '\n';
      }
    }
  }
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pneumatic-unit emulator: the board protocol (bridge/PROTOCOL.md) on a pseudo-terminal, with\n"
               "watchdog, faults, pressure lag, dead time and hysteresis, driving a first-order soft-plant\n"
               "stand-in; optionally a NatNet server streaming the plant's markers and rigid bodies."};
  std::string link = "/tmp/teleop_pneumatic";
  std::uint32_t boot_delay_ms = 300;
  em::PneumaticPlantConfig pc;
  double dead_ms = 20, ptau_ms = 80, ctau_ms = 250;
  bool natnet = false, multicast = false;
  em::NatNetServerConfig nc;
  std::string version = "4.1";
  double rate_hz = 120, latency_ms = 4, duration_s = 0;
  em::RigGeometry geo;
  std::string step_csv;
  double csv_noise = 0.002, hold_s = 3.0;
  app.add_option("--link", link, "symlink to the pty slave the follower opens");
  app.add_option("--segments", pc.segments, "segments (1..6)")->check(CLI::Range(1, 6));
  app.add_option("--boot-delay-ms", boot_delay_ms, "bootloader delay between port open and HELLO");
  app.add_option("--dead-time-ms", dead_ms, "valve/tubing dead time");
  app.add_option("--pressure-tau-ms", ptau_ms, "compartment pressure time constant");
  app.add_option("--curvature-tau-ms", ctau_ms, "curvature response time constant");
  app.add_option("--hysteresis", pc.hysteresis_rad, "play-operator half width [rad]");
  app.add_option("--torque-a", pc.torque_a_nm, "steady torque at full supply, compartment A [Nm]");
  app.add_option("--torque-b", pc.torque_b_nm, "steady torque at full supply, compartment B [Nm]");
  app.add_option("--stiffness", pc.stiffness, "segment stiffness k [Nm/rad]");
  app.add_option("--segment-length", geo.segment_length_m, "segment length for the markers [m]");
  app.add_flag("--natnet", natnet, "also run a NatNet server streaming the plant");
  app.add_option("--natnet-bind", nc.bind_address, "NatNet server address");
  app.add_option("--natnet-port", nc.command_port, "NatNet command port (0 = ephemeral)");
  app.add_option("--natnet-version", version, "NatNet version streamed (3.0, 3.1, 4.1)");
  app.add_flag("--multicast", multicast, "stream to the multicast group instead of unicast clients");
  app.add_option("--rate", rate_hz, "frame rate [Hz]")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--noise", nc.noise_m, "marker position noise, std per axis [m]");
  app.add_option("--latency-ms", latency_ms, "exposure -> transmit latency");
  app.add_option("--dropout", nc.dropout, "probability a frame is dropped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--occlusion", nc.occlusion, "probability a marker is flagged occluded")->check(CLI::Range(0.0, 1.0));
  app.add_option("--duration-s", duration_s, "stop after this long (0 = until SIGINT/SIGTERM)");
  app.add_option("--step-response-csv", step_csv, "write offline step responses for teleop_calibrate and exit");
  app.add_option("--csv-noise", csv_noise, "curvature noise added to the step-response CSV [rad]");
  app.add_option("--hold-s", hold_s, "how long each step is held before sampling [s]");
  CLI11_PARSE(app, argc, argv);

  try {
    pc.dead_time_s = dead_ms * 1e-3;
    pc.pressure_tau_s = ptau_ms * 1e-3;
    pc.curvature_tau_s = ctau_ms * 1e-3;
    if (!step_csv.empty()) return write_step_csv(step_csv, pc, csv_noise, hold_s);

    em::PneumaticPlant plant(pc);
    em::PtyBoard board(em::PtyBoardConfig{link, boot_delay_ms});
    std::optional<em::NatNetServer> server;
    if (natnet) {
      nc.version = em::app::parse_version(version);
      nc.multicast = multicast;
      nc.latency_s = latency_ms * 1e-3;
      server.emplace(nc);
    }
    std::printf("pneumatic emulator: %s -> %s%s\n", link.c_str(), board.slave_path().c_str(),
                server ? (", NatNet on " + nc.bind_address + ":" + std::to_string(server->command_port())).c_str() : "");
    std::fflush(stdout);
    em::app::install_signals();

    const auto t0 = std::chrono::steady_clock::now();
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    const double frame_period = 1.0 / rate_hz;
    double next_frame = 0;
    teleop::bridge::natnet::FrameOfData frame;
    for (std::uint64_t tick = 0; !em::app::g_stop; ++tick) {
      const auto now = std::chrono::steady_clock::now();
      const double t = std::chrono::duration<double>(now - t0).count();
      if (duration_s > 0 && t >= duration_s) break;
      plant.step(1e-3, board.board().channel_duty);
      for (std::size_t c = 0; c < plant.pressure_kpa().size(); ++c)
        board.board().pressure[c] = static_cast<std::uint16_t>(plant.pressure_kpa()[c] * 10.0 + 0.5);
      board.step(static_cast<std::uint32_t>(t * 1000.0));
      if (server) {
        if (t >= next_frame) {
          em::planar_frame(geo, plant.curvature(), frame);
          server->publish(frame, now);
          next_frame += frame_period;
        }
        server->service(now);
      }
      em::app::sleep_until(next, 1000000L);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_pneumatic_emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
