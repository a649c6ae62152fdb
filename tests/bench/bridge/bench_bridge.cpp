// Bridge figures: protocol encode/deframe cost, serial line budget, board logic per frame,
// NatNet parse, estimator and torque-map cost, duty -> telemetry latency over a pty.
// Prints a table and one JSON line. Not a test: numbers vary with the machine.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "board.h"
#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/bridge/pneumatic_link.hpp"
#include "teleop/bridge/torque_map.hpp"
#include "teleop/emulators/natnet_writer.hpp"
#include "teleop/emulators/pty_board.hpp"
#include "teleop/emulators/rig_geometry.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

template <class F>
double ns_per_call(int n, F&& f) {
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) f(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / n;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void sink(void*, const std::uint8_t*, std::size_t) {}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench_bridge: cost of the bridge's protocol, NatNet parsing, estimation and torque map, the\n"
      "serial line budget, and the SET_DUTIES -> TELEMETRY latency over a pty. Prints a table and one JSON line."};
  int samples = 200;
  app.add_option("--latency-samples", samples, "duty -> telemetry round trips to time")->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);
  volatile double keep = 0;
  // Protocol.
  tpu_message m = tb::make_message(TPU_SET_DUTIES, 1);
  m.body.set_duties.count = 3;
  tb::WireBuffer buf;
  const std::size_t duty_frame_bytes = tb::encode(m, buf).size();
  const double encode_ns = ns_per_call(200000, [&](int i) {
    m.seq = static_cast<std::uint16_t>(i);
    m.body.set_duties.duty[0] = static_cast<std::int16_t>(i % 10000);
    keep = keep + static_cast<double>(tb::encode(m, buf).size());
  });
  tpu_message t = tb::make_message(TPU_TELEMETRY, 1);
  t.body.telemetry.count = 3;
  tb::WireBuffer tbuf;
  const auto tele = tb::encode(t, tbuf);
  const std::size_t telemetry_bytes = tele.size();
  tb::Deframer d;
  const double deframe_ns = ns_per_call(100000, [&](int) {
    tpu_message out;
    for (auto b : tele) (void)d.push(b, out);
  });
  tpu_board board;
  tpu_board_init(&board, TPU_RESET_EXTERNAL, 0, &sink, nullptr);
  const auto dwire = tb::encode(m, buf);
  const double board_ns = ns_per_call(100000, [&](int i) {
    for (auto b : dwire) tpu_board_rx_byte(&board, b, static_cast<std::uint32_t>(i));
  });
  // 115200 baud 8N1 = 11520 bytes/s.
  const double telemetry_load = 100.0 * (100.0 * static_cast<double>(telemetry_bytes)) / 11520.0;
  const double max_duty_rate_hz = 11520.0 / static_cast<double>(duty_frame_bytes);

  // NatNet + estimation + map.
  em::RigGeometry g;
  const double q[3] = {0.2, 0.1, -0.3};
  tb::natnet::FrameOfData truth;
  em::planar_frame(g, q, truth);
  const auto pkt = em::write_frame_packet(truth, {4, 1, 0, 0});
  static tb::natnet::FrameOfData parsed;
  const double parse_ns = ns_per_call(100000, [&](int) {
    tb::natnet::PacketView pv;
    (void)tb::natnet::parse_packet(pkt, pv);
    keep = keep + static_cast<double>(tb::natnet::parse_frame(pv.payload, {4, 1, 0, 0}, parsed) ==
                                      tb::natnet::ParseError::kOk);
  });
  tb::PlanarEstimatorConfig pc;
  for (int k = 0; k <= 3; ++k) pc.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
  tb::ConfigurationEstimator est(pc);
  const double estimate_ns = ns_per_call(100000, [&](int i) { est.update(parsed, i * 0.008); });
  tb::Calibration cal;
  cal.segments.resize(3);
  for (auto& s : cal.segments) s.a.coefficients = s.b.coefficients = {0.0, 2.1, -1.8, 0.6};
  const tb::TorqueToPwm map(cal);
  const double map_ns = ns_per_call(1000000, [&](int i) { keep = keep + map.duty(i % 3, (i % 200) * 0.005 - 0.5); });

  // Duty -> telemetry latency over a pty (board ticks every 10 ms: expect 0..10 ms + transport).
  const std::string path = "/tmp/teleop_bench_pty_" + std::to_string(::getpid());
  em::PtyBoard pty(em::PtyBoardConfig{path, 50});
  tb::PneumaticConfig lc;
  lc.device = path;
  tb::PneumaticLink link(lc);
  const auto t0 = Clock::now();
  auto ms = [&] { return static_cast<std::uint32_t>((Clock::now() - t0) / 1ms); };
  while (link.state() != tb::LinkState::kReady && Clock::now() - t0 < 5s) {
    link.service(Clock::now());
    pty.step(ms());
    std::this_thread::sleep_for(200us);
  }
  std::vector<double> latency_ms;
  const double duty[3] = {0.1, 0.1, 0.1};
  for (int k = 0; k < samples && link.state() == tb::LinkState::kReady; ++k) {
    // Send at a varying phase of the board's 10 ms tick, as an unsynchronised host does.
    const auto wait_until = Clock::now() + std::chrono::microseconds((k * 3700) % 10000);
    while (Clock::now() < wait_until) {
      pty.step(ms());
      link.service(Clock::now());
      std::this_thread::sleep_for(100us);
    }
    (void)link.send_duties(duty, Clock::now());
    const auto sent = Clock::now();
    const auto seq = link.last_sent_duty_seq();
    while (Clock::now() - sent < 100ms) {
      pty.step(ms());
      link.service(Clock::now());
      if (link.telemetry().last_applied_seq == seq) break;
      std::this_thread::sleep_for(100us);
    }
    latency_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
  }

  std::printf("bridge figures\n");
  std::printf("  SET_DUTIES frame (3 segments)     %zu bytes, encode %.0f ns\n", duty_frame_bytes, encode_ns);
  std::printf("  TELEMETRY frame (3 segments)      %zu bytes, deframe+parse %.0f ns\n", telemetry_bytes, deframe_ns);
  std::printf("  board logic per SET_DUTIES (host) %.0f ns\n", board_ns);
  std::printf("  115200 baud: telemetry at 100 Hz  %.1f %% of the board->host line\n", telemetry_load);
  std::printf("  115200 baud: max SET_DUTIES rate  %.0f Hz\n", max_duty_rate_hz);
  std::printf("  NatNet 4.1 frame (%zu B) parse     %.0f ns\n", pkt.size(), parse_ns);
  std::printf("  planar estimator update (3 seg)   %.0f ns\n", estimate_ns);
  std::printf("  torque->duty (table inverse)      %.1f ns\n", map_ns);
  std::printf("  duty -> telemetry over pty        median %.2f ms, p99 %.2f ms (n=%zu)\n", percentile(latency_ms, 0.5),
              percentile(latency_ms, 0.99), latency_ms.size());
  std::printf(
      "{\"bench\":\"bridge\",\"duty_frame_bytes\":%zu,\"telemetry_frame_bytes\":%zu,\"encode_ns\":%.1f,"
      "\"deframe_parse_ns\":%.1f,\"board_frame_ns\":%.1f,\"telemetry_line_load_pct\":%.2f,"
      "\"max_duty_rate_hz\":%.0f,\"natnet_parse_ns\":%.1f,\"estimator_update_ns\":%.1f,\"torque_map_ns\":%.2f,"
      "\"duty_to_telemetry_ms_median\":%.3f,\"duty_to_telemetry_ms_p99\":%.3f}\n",
      duty_frame_bytes, telemetry_bytes, encode_ns, deframe_ns, board_ns, telemetry_load, max_duty_rate_hz, parse_ns,
      estimate_ns, map_ns, percentile(latency_ms, 0.5), percentile(latency_ms, 0.99));
  return keep > -1 ? 0 : 1;
}
