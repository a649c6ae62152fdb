// teleop_natnet_emulator: a stand-alone OptiTrack Motive stand-in streaming labelled markers
// and rigid bodies of a PCC robot moving on a scripted trajectory (sinusoids per segment).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common.hpp"
#include "teleop/emulators/natnet_server.hpp"
#include "teleop/emulators/rig_geometry.hpp"

namespace em = teleop::emulators;

int main(int argc, char** argv) {
  CLI::App app{
      "NatNet server emulator: answers NAT_CONNECT/keep-alive, NAT_REQUEST_MODELDEF (marker set \"rig\",\n"
      "rigid bodies \"base\", \"segment_1\", ...) and NAT_REQUEST (\"Bitstream,M.m\" switches the stream version\n"
      "as Motive 3.x does; refused with a response in multicast or for an unsupported version), streams\n"
      "FRAMEOFDATA (NatNet 3.0, 3.1, 4.0, 4.1: docs/bridge.md) unicast or multicast, with configurable rate,\n"
      "noise, latency, dropouts and occlusions. Motion:\n"
      "q_i(t) = amplitude sin(2 pi t / period + i) (planar); theta_i = |that| + 0.05, phi_i = 0.5 t + i (spatial)."};
  em::NatNetServerConfig nc;
  std::string version = "4.1", mode = "planar";
  int segments = 3;
  double rate_hz = 120, latency_ms = 4, duration_s = 0, amplitude = 0.8, period_s = 4.0;
  em::RigGeometry geo;
  app.add_option("--mode", mode, "planar (markers in the table plane) or spatial (rigid-body frames)")
      ->check(CLI::IsMember({"planar", "spatial"}));
  app.add_option("--segments", segments, "segments")->check(CLI::Range(1, 12));
  app.add_option("--bind", nc.bind_address, "server address");
  app.add_option("--port", nc.command_port, "command port (0 = ephemeral)");
  app.add_option("--natnet-version", version,
                 "NatNet version streamed: 3.0, 3.1, 4.0 (frames as 3.x) or 4.1 (section sizes, assets,\n"
                 "precision timestamp); anything else exits with code 2");
  app.add_flag("--multicast", nc.multicast, "stream to the multicast group");
  app.add_option("--group", nc.multicast_group, "multicast group");
  app.add_option("--data-port", nc.data_port, "multicast data port");
  app.add_option("--rate", rate_hz, "frame rate [Hz]")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--noise", nc.noise_m, "position noise, std per axis [m]");
  app.add_option("--latency-ms", latency_ms, "exposure -> transmit latency");
  app.add_option("--dropout", nc.dropout, "probability a frame is dropped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--occlusion", nc.occlusion, "probability a marker is flagged occluded")->check(CLI::Range(0.0, 1.0));
  app.add_option("--clock-offset-s", nc.clock_offset_s, "server clock = host clock - this");
  app.add_option("--amplitude", amplitude, "curvature amplitude [rad]");
  app.add_option("--period-s", period_s, "motion period [s]");
  app.add_option("--segment-length", geo.segment_length_m, "segment length [m]");
  app.add_option("--duration-s", duration_s, "stop after this long (0 = until SIGINT/SIGTERM)");
  CLI11_PARSE(app, argc, argv);
  const auto v = em::app::natnet_version_arg("teleop_natnet_emulator", version);
  if (!v) return em::app::kUsageExit;

  try {
    nc.version = *v;
    nc.model_definitions = em::rig_model_definitions(geo, segments + 1);
    nc.latency_s = latency_ms * 1e-3;
    em::NatNetServer server(nc);
    std::printf("natnet emulator: %s:%u, NatNet %s, %s, %.0f Hz\n", nc.bind_address.c_str(), server.command_port(),
                version.c_str(), nc.multicast ? "multicast" : "unicast", rate_hz);
    std::fflush(stdout);
    em::app::install_signals();
    const bool spatial = mode == "spatial";
    std::vector<double> q(static_cast<std::size_t>(spatial ? 2 * segments : segments));
    teleop::bridge::natnet::FrameOfData frame;
    const auto t0 = std::chrono::steady_clock::now();
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    double next_frame = 0;
    while (!em::app::g_stop) {
      const auto now = std::chrono::steady_clock::now();
      const double t = std::chrono::duration<double>(now - t0).count();
      if (duration_s > 0 && t >= duration_s) break;
      if (t >= next_frame) {
        for (int i = 0; i < segments; ++i) {
          const double s = amplitude * std::sin(2 * M_PI * t / period_s + i);
          if (spatial) {
            q[static_cast<std::size_t>(2 * i)] = std::abs(s) + 0.05;
            q[static_cast<std::size_t>(2 * i + 1)] = 0.5 * t + i;
          } else {
            q[static_cast<std::size_t>(i)] = s;
          }
        }
        if (spatial)
          em::spatial_frame(geo, q, frame);
        else
          em::planar_frame(geo, q, frame);
        server.publish(frame, now);
        next_frame += 1.0 / rate_hz;
      }
      server.service(now);
      em::app::sleep_until(next, 500000L);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_natnet_emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
