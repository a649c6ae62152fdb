// Spatial 3-DoF elbow (4.3.1, Table 4.1): the leader of the 4.5 scenario. Standard DH
// (A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)); link 1 massless, links 2 and 3 uniform solid
// cylinders of length a_i and radius link_radius (0: slender rods, COM mid-link, m L^2/12),
// under gravity. Base frame Rz(phi_base) Ry(alpha_base): "home pointing down" is alpha_base = pi.
#pragma once

#include <array>
#include <memory>
#include <numbers>

#include <Eigen/Core>

#include "teleop/model/basis_model.hpp"

namespace teleop::model {

struct Elbow3Params {
  std::array<double, 3> a{0.0, 1.0, 1.0};                       // [m]
  std::array<double, 3> alpha{std::numbers::pi / 2, 0.0, 0.0};  // [rad]
  std::array<double, 3> d{0.0, 0.0, 0.0};                       // [m], massless offsets
  double m2 = 1.0, m3 = 1.0;                                    // [kg]; Theta_r = [m_2, m_3]
  // Solid-cylinder radius [m]. With 0 (Table 4.1's rods) M_11 = 0 whenever both links are
  // parallel to the joint-1 axis (SEED_NOTES 2): scenarios set a small radius.
  double link_radius = 0.0;
  double phi_base = 0.0, alpha_base = 0.0;                     // [rad]
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();     // [m]
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // world [m/s^2]
};

class Elbow3 final : public BasisModel {
 public:
  Elbow3(std::string name, const Elbow3Params& p);
  [[nodiscard]] const Elbow3Params& parameters() const { return p_; }
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  // Point on link `body` (0..2) at fraction s of its length a_i.
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  struct Chain {
    std::array<Eigen::Matrix3d, 4> R;         // frames 0..3
    std::array<Eigen::Vector3d, 4> o, od, w;  // origins, their velocities, angular velocities
    std::array<Eigen::Vector3d, 3> start;     // start of the rod of link i (after d_i)
  };
  void chain(const VecQ& q, const VecQ& qdot, Chain& c) const;
  Elbow3Params p_;
  Eigen::Matrix3d base_R_;
};

}  // namespace teleop::model
