// The continuous-time reference of a scenario: the same file with both laws evaluated at
// the integrator's rate (RK4, control = plant rate, 100 kHz by default), so a 1 kHz run can
// say how far it is from the continuous law it approximates (docs/control.md, "Discrete time").
#pragma once

#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

inline constexpr double kContinuousReferenceRateHz = 100e3;

// A copy of sc with control_rate_hz = plant_rate_hz = rate_hz and RK4; the laws keep their
// discretization (the implicit one tends to the continuous law as the period shrinks, and
// stays stable on the small inertias where the explicit one would still need ~200 kHz).
// Throws ScenarioError on a rate <= 0.
[[nodiscard]] Scenario continuous_reference(const Scenario& sc, double rate_hz = kContinuousReferenceRateHz);

}  // namespace teleop::sim
