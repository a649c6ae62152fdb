// teleop_calibrate: fits the follower's torque -> PWM calibration (2.6.1.3) from recorded
// step responses and writes the YAML file the follower's bridge loads.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "teleop/bridge/calibration_fit.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Fit per-compartment cubic polynomials tau(u) = c0 + c1 u + c2 u^2 + c3 u^3 from step responses\n"
      "(constant PWM duty u -> steady curvature theta_ss, tau = k theta_ss) by least squares, and write\n"
      "the calibration YAML loaded by the follower (bridge::load_calibration).\n"
      "CSV columns (header required): segment,compartment,duty,curvature  (compartment a: tau > 0, b: tau < 0)"};
  std::string input, output;
  double stiffness = 1.0;
  double deadband = 0.0;
  double duty_min = 0.0;
  bool percent = false;
  app.add_option("input", input, "step-response CSV")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "calibration YAML to write")->required();
  app.add_option("-k,--stiffness", stiffness, "torsional stiffness k [Nm/rad] (the dissertation hypothesises 1)")
      ->check(CLI::PositiveNumber);
  app.add_option("--torque-deadband", deadband, "|tau| below this commands no valve [Nm]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duty-min", duty_min, "valve dead band: smallest duty commanded for a non-zero torque")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--duty-percent", percent, "duty column is in percent (0..100)");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto samples = teleop::bridge::read_step_csv(input, percent ? 100.0 : 1.0);
    auto fit = teleop::bridge::fit_calibration(samples, stiffness, duty_min);
    fit.calibration.torque_deadband = deadband;
    teleop::bridge::save_calibration(output, fit.calibration, "fitted by teleop_calibrate from " + input);
    std::printf("%-8s %-4s %7s %12s %10s  coefficients c0..c3\n", "segment", "comp", "samples", "rms [Nm]",
                "monotonic");
    for (const auto& r : fit.reports) {
      const auto& seg = fit.calibration.segments[static_cast<std::size_t>(r.segment)];
      const auto& c = r.compartment == 'a' ? seg.a : seg.b;
      std::printf("%-8d %-4c %7d %12.5f %10s  [%.5f, %.5f, %.5f, %.5f]\n", r.segment, r.compartment, r.samples,
                  r.rms_residual_nm, r.monotonic ? "yes" : "NO", c.coefficients[0], c.coefficients[1],
                  c.coefficients[2], c.coefficients[3]);
      if (!r.monotonic) {
        std::fprintf(stderr,
                     "warning: segment %d compartment %c: fit is not monotonic; the inverse uses its "
                     "monotone envelope\n",
                     r.segment, r.compartment);
      }
    }
    std::printf("wrote %s\n", output.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_calibrate: %s\n", e.what());
    return 1;
  }
  return 0;
}
