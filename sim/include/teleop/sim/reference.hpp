// Desired tip trajectory for tracking without a leader (Ch. 3.4): piecewise sinusoids,
// with exact velocity and acceleration for the law's feed-forward.
#pragma once

#include "teleop/control/task_space_law.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

inline control::RemoteState reference_at(const ReferenceSpec& ref, double t) {
  const ReferenceSegment* seg = &ref.segments.front();
  for (const auto& s : ref.segments)
    if (t >= s.start_s) seg = &s;
  const auto n = static_cast<Eigen::Index>(seg->offset.size());
  control::RemoteState r;
  r.X = model::VecX(n);
  r.Xdot = model::VecX(n);
  r.Xddot = model::VecX(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double w = seg->omega[k], a = seg->sin_amp[k], b = seg->cos_amp[k];
    const double sn = std::sin(w * t), cs = std::cos(w * t);
    r.X[i] = seg->offset[k] + a * sn + b * cs;
    r.Xdot[i] = w * (a * cs - b * sn);
    r.Xddot[i] = -w * w * (a * sn + b * cs);
  }
  return r;
}

}  // namespace teleop::sim
