// bench_sim: realtime factor (sim time / wall time, as summary.json's realtime_factor) of
// the simulator on the reference scenarios, without file output. Median of N runs, with the
// 1-minute load average before and after, since the 2 cores are shared with other jobs.
// Bars: planar_rtsbt_exp >= 200x, spatial_rtsbt >= 40x.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;

namespace {

double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1.0;
  f >> l;
  return l;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Realtime factor of teleop_sim on the reference scenarios (median of N runs)."};
  int repeats = 3;
  std::vector<std::string> names{"planar_rtsbt_exp", "spatial_rtsbt"};
  app.add_option("-n,--repeats", repeats, "runs per scenario (median reported)")->check(CLI::PositiveNumber);
  app.add_option("--scenario", names, "scenario names in sim/scenarios (without .yaml)");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json out{{"bench", "sim"}, {"repeats", repeats}, {"load_before", load_average()}};
  for (const auto& name : names) {
    const auto sc = sim::load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/" + name + ".yaml");
    std::vector<double> rtf, law_us;
    bool diverged = false;
    for (int i = 0; i < repeats; ++i) {
      const auto r = sim::run_scenario(sc, sim::RunOptions{});
      rtf.push_back(r.sim_time_s / r.wall_s);
      law_us.push_back(r.control_step_mean_us);
      diverged = diverged || r.diverged;
    }
    const double med = median(rtf);
    std::printf("%-18s %5.0f s sim: realtime factor median %.1fx (min %.1f, max %.1f), laws %.2f us/tick%s\n",
                name.c_str(), sc.duration_s, med, *std::min_element(rtf.begin(), rtf.end()),
                *std::max_element(rtf.begin(), rtf.end()), median(law_us), diverged ? " DIVERGED" : "");
    out[name] = {{"realtime_factor_median", med},
                 {"realtime_factors", rtf},
                 {"laws_us_per_tick", median(law_us)},
                 {"diverged", diverged}};
  }
  out["load_after"] = load_average();
  std::printf("load average (1 min): %.2f before, %.2f after\n", out["load_before"].get<double>(),
              out["load_after"].get<double>());
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
