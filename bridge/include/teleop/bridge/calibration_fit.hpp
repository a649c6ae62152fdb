// Fits the torque -> PWM calibration (2.6.1.3) from step-response data: for each compartment,
// steady curvature theta_ss at several constant duties, torque tau = k * theta_ss, and a
// least-squares cubic tau(u). Used by tools/teleop_calibrate; start-up code (allocates, throws).
#pragma once

#include <string>
#include <vector>

#include "teleop/bridge/torque_map.hpp"

namespace teleop::bridge {

struct StepSample {
  int segment{0};
  char compartment{'a'};  // 'a' (positive torque) or 'b'
  double duty{0};         // [0, 1]
  double curvature{0};    // steady-state curvature [rad]
};

struct CompartmentFitReport {
  int segment{0};
  char compartment{'a'};
  int samples{0};
  double rms_residual_nm{0};
  bool monotonic{true};  // fitted polynomial non-decreasing on [duty_min, duty_max]
};

struct FitResult {
  Calibration calibration;
  std::vector<CompartmentFitReport> reports;
};

// Reads "segment,compartment,duty,curvature" (header line required; '#' comments allowed).
// duty_scale divides the duty column (100 for percent). Throws "<file>:<line>: <reason>".
[[nodiscard]] std::vector<StepSample> read_step_csv(const std::string& path, double duty_scale = 1.0);

// Throws if a compartment has fewer than 4 distinct duties or a segment misses one.
// duty_min: the valves' dead band edge (the inverse never commands less than this for a
// non-zero torque); the fit's range ends at the largest duty measured.
[[nodiscard]] FitResult fit_calibration(const std::vector<StepSample>& samples, double stiffness,
                                        double duty_min = 0.0);

}  // namespace teleop::bridge
