// Local kinematics of one spatial PCC segment (4.2.1) in either chart: the pose at arc
// fraction s relative to the segment's base frame, and per coordinate the rates SpatialPcc
// composes with the base frame (same composition, quadrature and point terms for both charts).
#pragma once

#include <array>

#include <Eigen/Core>

namespace teleop::model::spatial {

struct SegmentLocal {
  Eigen::Matrix3d R;     // orientation at s in the segment's base frame
  Eigen::Vector3d t;     // position at s in that frame [m]
  Eigen::Vector3d tdot;  // d/dt t along qdot
  // Per coordinate a of the segment: dt/dq_a, its rate d/dt(dt/dq_a), the angular velocity
  // column w_a ([w_a]x = dR/dq_a R^T, base-frame components) and its rate d/dt w_a.
  std::array<Eigen::Vector3d, 2> dt, dtdot, w, wdot;
};

// (theta, phi): R = Rz(phi) Ry(theta s) Rz(-phi), t = L [c_phi s F, s_phi s F, s G](theta s).
void local_bend_angle(double L, double s, double th, double ph, double thd, double phd, SegmentLocal& out) noexcept;

// (theta_x, theta_y) = (u, v): R = exp([phi]x), phi = s (-v, u, 0), t = L [s^2 S2 u, s^2 S2 v, s S1].
void local_bend_vector(double L, double s, double u, double v, double ud, double vd, SegmentLocal& out) noexcept;

}  // namespace teleop::model::spatial
