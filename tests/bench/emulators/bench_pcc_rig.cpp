// How much of the emulator's 1 ms tick the rig's plant takes: PccRig::step (valves + the
// scenario's PCC truth plant at its plant rate) under changing duties. Prints figures and one
// JSON line. Usage: bench_pcc_rig [scenario.yaml] [ticks]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "teleop/emulators/pcc_rig.hpp"

namespace em = teleop::emulators;

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string(TELEOP_SCENARIO_DIR) + "/planar_rtsbt_rig.yaml";
  const int ticks = argc > 2 ? std::atoi(argv[2]) : 20000;
  const auto sc = teleop::sim::load_scenario(file);
  em::PccRig rig(sc, em::PneumaticValvesConfig{});
  const auto n = rig.dof();
  std::vector<std::uint16_t> duty(2 * n, 0);
  std::vector<double> us(static_cast<std::size_t>(ticks));
  for (int t = 0; t < ticks; ++t) {
    // A slow sweep through both compartments of every segment, so the arm keeps moving.
    for (std::size_t i = 0; i < n; ++i) {
      const double u = 0.6 * std::sin(2.0 * M_PI * (t * 1e-3) / 3.0 + static_cast<double>(i));
      duty[2 * i] = static_cast<std::uint16_t>(u > 0 ? u * 10000 : 0);
      duty[2 * i + 1] = static_cast<std::uint16_t>(u < 0 ? -u * 10000 : 0);
    }
    const auto a = std::chrono::steady_clock::now();
    rig.step(duty);
    us[static_cast<std::size_t>(t)] =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
  }
  double sum = 0;
  for (double v : us) sum += v;
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  const double mean = sum / ticks, p50 = sorted[sorted.size() / 2], p99 = sorted[sorted.size() * 99 / 100],
               mx = sorted.back();
  std::printf("PccRig::step on %s (%s, %zu segments, plant rate %.0f Hz), %d ticks:\n", sc.name.c_str(),
              std::string(rig.plant().model().name()).c_str(), n, sc.plant_rate_hz, ticks);
  std::printf("  mean %.2f us, p50 %.2f us, p99 %.2f us, max %.1f us = %.1f %% of the 1 ms tick (mean)\n", mean, p50,
              p99, mx, mean / 10.0);
  std::printf(
      "{\"bench\":\"pcc_rig_step\",\"scenario\":\"%s\",\"ticks\":%d,\"mean_us\":%.3f,\"p50_us\":%.3f,"
      "\"p99_us\":%.3f,\"max_us\":%.3f,\"finite\":%s}\n",
      sc.name.c_str(), ticks, mean, p50, p99, mx, rig.plant().finite() ? "true" : "false");
  return 0;
}
