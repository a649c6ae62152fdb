// Spatial PCC soft robot with distributed mass (4.2): n segments, q = [theta_1, phi_1, ...]
// (bend angle, bending plane) or, in the bend-vector chart, q = [theta_1 cos phi_1,
// theta_1 sin phi_1, ...], which is regular at straight (pcc_chart.hpp). Uniform solid
// cylinders (rho_i = m_i d / pi, radius d D_i / 2: SEED_NOTES 4.2.1 erratum); the
// cross-section integral is done in closed form, the arc integral by Gauss-Legendre.
// Straight, the robot lies along the z axis of its base frame Rz(phi_base) Ry(alpha_base).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "teleop/model/basis_model.hpp"
#include "teleop/model/pcc_chart.hpp"
#include "teleop/model/pcc_segment.hpp"
#include "teleop/model/quadrature.hpp"

namespace teleop::model {

struct SpatialPccParams {
  std::vector<PccSegment> segments;
  double phi_base = 0.0;                                    // base frame rotation about world z [rad]
  double alpha_base = 0.0;                                  // then about the new y axis [rad]; pi points the robot down
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // [m], world frame
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();        // world acceleration [m/s^2]
  int quadrature_order = kDefaultQuadratureOrder;
  // Theta = [m_1..m_n, k, beta] (one k, beta for all segments) or [m_1..m_n, k_1..k_n, beta_1..beta_n].
  bool shared_elastic = true;
  // Coordinates of each segment's bend. kBendVector: K_i = k_i I, B_i = beta_i I (the same
  // elastic energy k theta^2 / 2 and damping beta (thetadot^2 + theta^2 phidot^2) / 2).
  PccChart chart = PccChart::kBendAngle;
};

class SpatialPcc final : public BasisModel {
 public:
  // Throws std::invalid_argument on an empty or too long segment list, bad values, or
  // shared_elastic with segments that disagree in k or beta.
  SpatialPcc(std::string name, const SpatialPccParams& p);
  [[nodiscard]] const SpatialPccParams& parameters() const { return p_; }
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  // The point on the central axis of segment `body` at arc fraction s.
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;
  // World rotation of the base frame, Rz(phi_base) Ry(alpha_base).
  [[nodiscard]] Eigen::Matrix3d base_rotation() const { return base_R_; }
  [[nodiscard]] PccChart chart() const { return p_.chart; }

  // World-frame twist of one coordinate: dp/dq_a = W x p + V for every point downstream,
  // and d/dt of that column = Wd x p + W x pdot + Vd.
  struct CoordTwist {
    Eigen::Vector3d W, V, Wd, Vd;
  };
  // Pose and velocity of a frame on the central axis.
  struct Frame {
    Eigen::Matrix3d R;
    Eigen::Vector3d o, omega, vo;
  };

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  // Frame at arc fraction s of segment i (given its base frame) and the twists of its two
  // coordinates there: the chart's local kinematics composed with the base frame.
  void segment_point(int i, double s, const Frame& base, const VecQ& q, const VecQ& qdot, Frame& out, CoordTwist& tw_0,
                     CoordTwist& tw_1) const;
  SpatialPccParams p_;
  Quadrature quad_;
  Eigen::Matrix3d base_R_;
};

}  // namespace teleop::model
