// A measurement fault between a plant and its side (law, monitors, outgoing state): what a
// MoCap estimator delivers when its calibration is off (a constant bias in q from bias_at_s on)
// or when its stream freezes (q held at its last value, qdot zero, from freeze_at_s for
// freeze_for_s). The side then sees, and sends, the state the faulty sensor reports, as a node
// does; the plant is unaware. Used by the monitors' labelled evaluation (docs/monitor.md).
#pragma once

#include <limits>
#include <vector>

#include "teleop/model/types.hpp"

namespace teleop::sim {

struct SensorFaultParams {
  std::vector<double> bias;  // added to q [controller coordinates]; empty = none
  double bias_at_s = 0.0;
  double freeze_at_s = std::numeric_limits<double>::infinity();
  double freeze_for_s = std::numeric_limits<double>::infinity();
  [[nodiscard]] bool enabled() const noexcept {
    return !bias.empty() || freeze_at_s < std::numeric_limits<double>::infinity();
  }
};

class SensorFault {
 public:
  SensorFault(const SensorFaultParams& p, int dof);
  // Rewrites the measured q, qdot in place for time t. Allocation-free.
  void apply(double t, model::VecQ& q, model::VecQ& qdot) noexcept;

 private:
  SensorFaultParams p_;
  model::VecQ bias_, held_q_;
  bool holding_ = false;
};

}  // namespace teleop::sim
