// Planar 2-DoF rigid elbow (App. A.3), horizontal plane, no gravity: the leader of Ch. 2
// and of the 4.6 experiment. Closed forms with the SEED_NOTES A.3 errata applied.
// Convention (A.3's J): q_1 from the world x axis, h = [L1 c1 + L2 c12, L1 s1 + L2 s12].
#pragma once

#include <array>
#include <memory>

#include "teleop/model/basis_model.hpp"

namespace teleop::model {

struct Elbow2Params {
  std::array<double, 2> length{1.0, 1.0};   // L_1, L_2 [m]
  std::array<double, 2> mass{1.0, 1.0};     // m_1, m_2 [kg], COM mid-link
  std::array<double, 2> inertia{0.0, 0.0};  // I_1, I_2 about the COM [kg m^2]
  // Theta: Minimal = [Theta_1, Theta_2, Theta_3] (A.3), Physical = [m_1, m_2, I_1, I_2].
  enum class ThetaSet { Minimal, Physical } theta_set = ThetaSet::Minimal;
};

class Elbow2 final : public BasisModel {
 public:
  // Throws std::invalid_argument on non-positive lengths or negative masses.
  Elbow2(std::string name, const Elbow2Params& p);
  [[nodiscard]] const Elbow2Params& parameters() const { return p_; }
  // A.3: Theta_1 = 0.25 m1 L1^2 + m2 (L1^2 + 0.25 L2^2) + I1 + I2, Theta_2 = 0.5 m2 L1 L2,
  // Theta_3 = 0.25 m2 L2^2 + I2 (whatever the Theta set).
  [[nodiscard]] std::array<double, 3> minimal_params() const;
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  Elbow2(std::string name, const Elbow2Params& p, const std::array<double, 3>& theta_min);
  // Column k: d Theta_min / d [m1, m2, I1, I2]_k.
  [[nodiscard]] std::array<std::array<double, 3>, 4> minimal_from_physical() const;
  Elbow2Params p_;
  // The dynamics are evaluated from these; for the Minimal set they are the truth and the
  // masses in p_ are only what the model was first built from.
  std::array<double, 3> theta_min_{};
};

}  // namespace teleop::model
