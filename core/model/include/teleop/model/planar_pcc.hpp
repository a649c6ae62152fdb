// Planar PCC soft robot with distributed mass (3.2): n segments, q = curvature per segment,
// uniform density rho_i = m_i over s in [0, 1], d in [-0.5, 0.5] (lateral offset d D_i,
// perpendicular form of the 3.2.1 erratum). The width integral is closed form
// (m D^2/12 alpha-dot^2), the arc integral Gauss-Legendre. Straight, the robot lies along +y.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "teleop/model/basis_model.hpp"
#include "teleop/model/pcc_segment.hpp"
#include "teleop/model/quadrature.hpp"

namespace teleop::model {

struct PlanarPccParams {
  std::vector<PccSegment> segments;
  Eigen::Vector2d base_position = Eigen::Vector2d::Zero();  // [m]
  double base_angle = 0.0;                                  // [rad] from +y towards +x
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();        // in-plane acceleration [m/s^2]; 0: horizontal
  int quadrature_order = kDefaultQuadratureOrder;
  bool shared_elastic = true;  // Theta = [m_1..m_n, k, beta], else per-segment k_i, beta_i
};

class PlanarPcc final : public BasisModel {
 public:
  PlanarPcc(std::string name, const PlanarPccParams& p);
  [[nodiscard]] const PlanarPccParams& parameters() const { return p_; }
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  PlanarPccParams p_;
  Quadrature quad_;
};

// Shared Theta bookkeeping of the planar soft models: names "m_i", then "k"/"beta" (or per segment).
namespace detail {
std::vector<std::string> pcc_theta_names(std::size_t n, bool shared, const std::vector<std::string>& extra_masses);
void check_pcc_segments(const std::vector<PccSegment>& segs, bool shared, std::size_t extra, const char* who);
}  // namespace detail

}  // namespace teleop::model
