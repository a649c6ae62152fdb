#include "teleop/sim/continuous_reference.hpp"

#include <string>

namespace teleop::sim {

Scenario continuous_reference(const Scenario& sc, double rate_hz) {
  if (!(rate_hz > 0)) throw ScenarioError(sc.file + ": continuous reference rate must be > 0");
  Scenario c = sc;
  c.control_rate_hz = rate_hz;
  c.plant_rate_hz = rate_hz;
  c.integrator = Integrator::kRk4;
  c.name = sc.name + "_continuous";
  return c;
}

}  // namespace teleop::sim
