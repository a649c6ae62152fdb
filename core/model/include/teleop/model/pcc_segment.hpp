// Parameters of one constant-curvature segment, shared by the planar (3.2), spatial (4.2)
// and augmented (2.2) soft-robot models.
#pragma once

namespace teleop::model {

struct PccSegment {
  double length = 1.0;     // L_i [m], along the inextensible central axis
  double diameter = 0.05;  // D_i [m]: planar thickness or spatial cross-section diameter
  double mass = 1.0;       // m_i [kg]: the density rho_i integrates to it
  double stiffness = 0.5;  // k_i [Nm/rad]
  double damping = 0.05;   // beta_i [Nms/rad]
};

// Number of Gauss-Legendre points per segment. 10 keeps M within 1e-9 relative of the
// converged value for every preset for |theta_i| <= pi (tests/unit/model pins this).
inline constexpr int kDefaultQuadratureOrder = 10;

}  // namespace teleop::model
