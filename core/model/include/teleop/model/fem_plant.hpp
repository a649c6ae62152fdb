// The FEM "truth" plant of 2.5.1: each planar CC segment discretised into N equal rigid
// links (uniform rods, mass m_i/N, length L_i/N) joined by torsional spring-dampers with
// parallel axes; joint j sits at the proximal end of link j. Every joint of a segment gets
// the segment's torque (tau_sim = A tau_s) and the segment curvature is the sum of its
// joint angles (q_s = A^T q_sim). A plant for simulation, not a controller model.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "teleop/model/basis_model.hpp"
#include "teleop/model/pcc_segment.hpp"

namespace teleop::model {

struct FemPlantParams {
  std::vector<PccSegment> segments;  // length and mass used; k, beta ignored (joint values below)
  int links_per_segment = 6;         // N
  double joint_stiffness = 3.0;      // [Nm/rad] per joint
  double joint_damping = 1.2;        // [Nms/rad] per joint
  Eigen::Vector2d base_position = Eigen::Vector2d::Zero();
  double base_angle = 0.0;                            // [rad] from +y towards +x
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  // 0: horizontal plane (2.5.1)
};

class FemPlant final : public BasisModel {
 public:
  // Theta = [m_1..m_n (segment masses), k_joint, d_joint].
  FemPlant(std::string name, const FemPlantParams& p);
  [[nodiscard]] const FemPlantParams& parameters() const { return p_; }
  [[nodiscard]] std::unique_ptr<Model> with_params(const VecP& theta) const override;
  void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const override;
  // Segment `body` at arc fraction s: along its chain of links.
  void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const override;
  [[nodiscard]] double potential_energy(const VecQ& q) const override;
  void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                       MatXQ& Jpdot) const override;

  [[nodiscard]] int num_segments() const { return static_cast<int>(p_.segments.size()); }
  // A in tau_sim = A tau_s (2.5.1): (n N) x n, ones on each segment's rows.
  [[nodiscard]] Eigen::MatrixXd transmission_matrix() const;
  // q_s = A^T q_sim (and the same for velocities): the map back to curvatures. No allocation.
  void to_curvatures(const VecQ& q_sim, VecQ& q_s) const;
  // tau_sim = A tau_s. No allocation.
  void to_joint_torques(const VecQ& tau_s, VecQ& tau_sim) const;
  // N springs in series: k_i = k_joint / N, d_i = d_joint / N (2.5.1: 3 -> 0.5, 1.2 -> 0.2).
  [[nodiscard]] double equivalent_segment_stiffness() const { return p_.joint_stiffness / p_.links_per_segment; }
  [[nodiscard]] double equivalent_segment_damping() const { return p_.joint_damping / p_.links_per_segment; }
  // A configuration with the given curvatures spread evenly over each segment's joints.
  void from_curvatures(const VecQ& q_s, VecQ& q_sim) const;

 protected:
  void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const override;

 private:
  struct Chain;
  void chain(const VecQ& q, const VecQ& qdot, Chain& c) const;
  FemPlantParams p_;
};

}  // namespace teleop::model
