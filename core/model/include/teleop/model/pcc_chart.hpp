// The two charts of a spatial PCC segment's bend (4.2.1): the dissertation's bend angle and
// bending-plane angle (theta, phi), singular at theta = 0 where phi is undefined, and the
// bend vector (theta_x, theta_y) = theta (cos phi, sin phi), regular everywhere (Della Santina,
// Bicchi, Rus, RA-L 2020). Converts states between them, per segment and for whole q, qdot.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "teleop/model/types.hpp"

namespace teleop::model {

enum class PccChart {
  kBendAngle,   // q_i = (theta_i, phi_i) [rad], the dissertation's (4.2)
  kBendVector,  // q_i = theta_i (cos phi_i, sin phi_i) [rad], the rotation axis turned by -90 deg
};

// One segment's coordinates and velocities in one chart.
struct SegmentState {
  Eigen::Vector2d q, qdot;
};

// d(theta_x, theta_y)/d(theta, phi) = [[cos phi, -theta sin phi], [sin phi, theta cos phi]]:
// maps (thetadot, phidot) to the bend vector's rate; singular exactly where (theta, phi) is.
[[nodiscard]] inline Eigen::Matrix2d bend_vector_jacobian(double theta, double phi) noexcept {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix2d T;
  T << c, -theta * s, s, theta * c;
  return T;
}

// (theta, phi), (thetadot, phidot) -> (theta_x, theta_y) and its rate.
[[nodiscard]] inline SegmentState bend_vector_from_angles(const SegmentState& a) noexcept {
  const double c = std::cos(a.q[1]), s = std::sin(a.q[1]);
  SegmentState b;
  b.q << a.q[0] * c, a.q[0] * s;
  b.qdot << c * a.qdot[0] - a.q[0] * s * a.qdot[1], s * a.qdot[0] + a.q[0] * c * a.qdot[1];
  return b;
}

// (theta_x, theta_y) and its rate -> theta >= 0, phi = atan2(theta_y, theta_x) and their rates.
// A straight segment (theta = 0) has no bending plane: it gets phi = phi_hint, thetadot the
// rate along that plane and phidot = 0 (the rate across it has no (theta, phi) image there).
// theta < 0 never comes out; (-theta, phi + pi) is the same bend.
[[nodiscard]] inline SegmentState bend_angles_from_vector(const SegmentState& b, double phi_hint) noexcept {
  const double theta = std::hypot(b.q[0], b.q[1]);
  SegmentState a;
  if (!(theta > 0.0)) {
    const double c = std::cos(phi_hint), s = std::sin(phi_hint);
    a.q << 0.0, phi_hint;
    a.qdot << c * b.qdot[0] + s * b.qdot[1], 0.0;
    return a;
  }
  // Direction cosines from the vector itself (no theta^2: nothing underflows near straight).
  const double c = b.q[0] / theta, s = b.q[1] / theta;
  a.q << theta, std::atan2(b.q[1], b.q[0]);
  a.qdot << c * b.qdot[0] + s * b.qdot[1], (c * b.qdot[1] - s * b.qdot[0]) / theta;
  return a;
}

// Whole robot: q = [q_1, q_2, ...] two entries per segment. No allocation.
inline void bend_vector_state(const VecQ& q_angle, const VecQ& qdot_angle, VecQ& q_vec, VecQ& qdot_vec) noexcept {
  q_vec.resize(q_angle.size());
  qdot_vec.resize(q_angle.size());
  for (int i = 0; i + 1 < q_angle.size(); i += 2) {
    const SegmentState b = bend_vector_from_angles(
        {Eigen::Vector2d(q_angle[i], q_angle[i + 1]), Eigen::Vector2d(qdot_angle[i], qdot_angle[i + 1])});
    q_vec.segment<2>(i) = b.q;
    qdot_vec.segment<2>(i) = b.qdot;
  }
}

// phi_hint: a (theta, phi) configuration (e.g. the previous one) whose phi_i a straight
// segment keeps; nullptr gives phi_i = 0 there.
inline void bend_angle_state(const VecQ& q_vec, const VecQ& qdot_vec, VecQ& q_angle, VecQ& qdot_angle,
                             const VecQ* phi_hint = nullptr) noexcept {
  q_angle.resize(q_vec.size());
  qdot_angle.resize(q_vec.size());
  for (int i = 0; i + 1 < q_vec.size(); i += 2) {
    const double hint = phi_hint != nullptr && phi_hint->size() > i + 1 ? (*phi_hint)[i + 1] : 0.0;
    const SegmentState a = bend_angles_from_vector(
        {Eigen::Vector2d(q_vec[i], q_vec[i + 1]), Eigen::Vector2d(qdot_vec[i], qdot_vec[i + 1])}, hint);
    q_angle.segment<2>(i) = a.q;
    qdot_angle.segment<2>(i) = a.qdot;
  }
}

}  // namespace teleop::model
