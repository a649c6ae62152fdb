// teleop_sim: runs one scenario file in simulated time as fast as it can and writes
// DIR/log.csv, DIR/summary.json and DIR/*.png. Exit code 0 on a finished run, 1 on a
// bad scenario, 2 when the run diverged.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "teleop/sim/continuous_reference.hpp"
#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Simulate a bilateral teleoperation scenario (RTSBT / ATSBT) faster than real time."};
  std::string scenario_file, out_dir;
  std::vector<std::string> sets;
  bool no_plots = false, no_log = false, quiet = false, continuous = false;
  double continuous_rate_hz = teleop::sim::kContinuousReferenceRateHz;
  app.add_option("--scenario", scenario_file, "scenario YAML (see sim/scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output directory (created)")->required();
  app.add_option("--set", sets, "override a scenario key: dotted.key=value (YAML value), repeatable");
  app.add_flag("--no-plots", no_plots, "skip the gnuplot PNGs");
  app.add_flag("--no-log", no_log, "skip log.csv (and the plots)");
  app.add_flag("-q,--quiet", quiet, "no progress bar and no summary on stdout");
  app.add_flag("--continuous", continuous,
               "run the scenario's continuous-time reference instead: both laws evaluated at the integrator's "
               "rate (RK4, --continuous-rate), to compare a 1 kHz run against the continuous law it approximates");
  app.add_option("--continuous-rate", continuous_rate_hz, "control = plant rate of --continuous [Hz]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.footer(
      "Examples:\n"
      "  teleop_sim --scenario sim/scenarios/spatial_rtsbt.yaml --out out/spatial\n"
      "  teleop_sim --scenario sim/scenarios/spatial_rtsbt.yaml --out out/spatial_ct --continuous\n"
      "  teleop_sim --scenario sim/scenarios/spatial_rtsbt.yaml --out out/explicit --set discretization=explicit\n"
      "Exit codes: 0 finished, 1 bad scenario or arguments, 2 diverged.");
  CLI11_PARSE(app, argc, argv);

  teleop::sim::Scenario sc;
  try {
    sc = teleop::sim::load_scenario(scenario_file, sets);
    if (continuous) sc = teleop::sim::continuous_reference(sc, continuous_rate_hz);
  } catch (const teleop::sim::ScenarioError& e) {
    std::cerr << "teleop_sim: " << e.what() << "\n";
    return 1;
  }
  teleop::sim::RunOptions opt;
  opt.out_dir = out_dir;
  opt.write_log = !no_log;
  opt.plots = !no_plots;
  const bool tty = !quiet && isatty(STDERR_FILENO);
  if (tty) {
    opt.progress = [&](double f) {
      const int width = 40, filled = static_cast<int>(f * width);
      std::fprintf(stderr, "\r%s [%.*s%*s] %5.1f%%", sc.name.c_str(), filled,
                   "########################################", width - filled, "", 100.0 * f);
      if (f >= 1.0) std::fputc('\n', stderr);
      std::fflush(stderr);
    };
  }
  teleop::sim::RunResult r;
  try {
    r = teleop::sim::run_scenario(sc, opt);
  } catch (const teleop::sim::ScenarioError& e) {
    std::cerr << "teleop_sim: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "teleop_sim: " << e.what() << "\n";
    return 1;
  }
  if (!quiet) {
    const auto& s = r.summary;
    std::printf("%s: %zu steps, %.1f s simulated in %.2f s (%.1fx real time)%s\n", sc.name.c_str(), r.steps,
                r.sim_time_s, r.wall_s, s["realtime_factor"].get<double>(), r.diverged ? ", DIVERGED" : "");
    std::printf("sync error rms %.4f m, max %.4f m, final %.4f m; max |tau| %.3f; written to %s\n",
                s["sync_error_m"]["rms"].get<double>(), s["sync_error_m"]["max"].get<double>(),
                s["sync_error_m"]["final"].get<double>(), s["max_abs_torque"].get<double>(), out_dir.c_str());
    if (r.diverged) std::printf("%s\n", r.divergence_reason.c_str());
  }
  return r.diverged ? 2 : 0;
}
