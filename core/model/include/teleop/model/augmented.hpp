// The augmented formulation (2.2, Della Santina et al.): each planar CC segment as an RPPR
// rigid chain, xi_i = [q/2, L sin(q/2)/q, L sin(q/2)/q, q/2], with the segment mass lumped
// at the chord centre and a tip mass m_e. Reduced to q as M_s = J_zeta^T M J_zeta, which for
// lumped point masses is sum m J_c^T J_c; C is the Christoffel C of M_s. For comparisons
// with the distributed-mass model (Fig. 3.2) and as the Ch. 2 controller model.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "teleop/model/basis_model.hpp"
#include "teleop/model/pcc_segment.hpp"

namespace teleop::model {

struct AugmentedParams {
  std::vector<PccSegment> segments;  // diameter unused
  double tip_mass = 0.0;             // m_e [kg]
  Eigen::Vector2d base_position = Eigen::Vector2d::Zero();
  double base_angle = 0.0;                            // [rad] from +y towards +x
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  // 0: horizontal plane (2.5.1)
  bool shared_elastic = true;  // Theta = [m_1..m_n, m_e, k, d] (2.5.3), else per-segment k_i, d_i
};

class Augmented final : public BasisModel {
 public:
  Augmented(std::string name, const AugmentedParams& p);
  [[nodiscard]] const AugmentedParams& parameters() const { return p_; }
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  // A point on the PCC arc of segment `body` (the augmented chain shares its kinematics).
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;
  // zeta(q) of (2.2): the RPPR joint values of every segment, 4 per segment.
  [[nodiscard]] Eigen::VectorXd augmented_configuration(const Eigen::VectorXd& q) const;

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  AugmentedParams p_;
};

}  // namespace teleop::model
