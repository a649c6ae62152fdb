#include "teleop/model/presets.hpp"

#include <numbers>
#include <stdexcept>

namespace teleop::model {
namespace {
VecP vec(std::initializer_list<double> v) {
  VecP t(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v) t[i++] = x;
  return t;
}
}  // namespace

// 2.5.3: links [1.55, 1.45] m, 1 kg each; inertias not given: uniform rods m L^2 / 12.
// Theta = [Theta_1, Theta_2, Theta_3] (A.3 minimal set, as 2.5.3 uses).
Elbow2Params elbow2_sim_params() {
  Elbow2Params p;
  p.length = {1.55, 1.45};
  p.mass = {1.0, 1.0};
  p.inertia = {1.55 * 1.55 / 12.0, 1.45 * 1.45 / 12.0};
  p.theta_set = Elbow2Params::ThetaSet::Minimal;
  return p;
}

// 4.6: virtual leader L [0.2, 0.2] m, m [0.2, 0.2] kg, I [0.003, 0.003] kg m^2,
// Theta_r = [m_1, m_2, I_1, I_2].
Elbow2Params elbow2_exp_params() {
  Elbow2Params p;
  p.length = {0.2, 0.2};
  p.mass = {0.2, 0.2};
  p.inertia = {0.003, 0.003};
  p.theta_set = Elbow2Params::ThetaSet::Physical;
  return p;
}

// Table 4.1, base turned by Ry(pi) ("home pointing down", SEED_NOTES 7), slender rods.
Elbow3Params elbow3_sim_params() {
  Elbow3Params p;
  p.alpha_base = std::numbers::pi;
  p.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  return p;
}

// 4.5: two segments L 1 m, D 0.1 m, m 1 kg, k 0.4, beta 0.25, base pointing down, g 9.81.
SpatialPccParams spatial2_sim_params() {
  SpatialPccParams p;
  p.segments.assign(2, PccSegment{1.0, 0.1, 1.0, 0.4, 0.25});
  p.alpha_base = std::numbers::pi;
  p.phi_base = 0.0;
  p.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  p.shared_elastic = true;
  return p;
}

// The 4.5 robot in the bend-vector chart q_i = theta_i (cos phi_i, sin phi_i): same physics
// and Theta, no singularity at straight (K = k I, B = beta I).
SpatialPccParams spatial2_sim_cv_params() {
  SpatialPccParams p = spatial2_sim_params();
  p.chart = PccChart::kBendVector;
  return p;
}

// 3.4: three segments L 1 m, width D 0.05 m, m 5 kg, k 0.5, beta 0.05, horizontal plane.
// Theta = [m_1, m_2, m_3, k, beta] (3.4.1).
PlanarPccParams planar3_sim_params() {
  PlanarPccParams p;
  p.segments.assign(3, PccSegment{1.0, 0.05, 5.0, 0.5, 0.05});
  return p;
}

// 4.6 / 3.5: three segments L 0.125 m, m 0.080 kg, k 0.75, d 0.2; the thickness is not
// given: D = 0.02 m. Horizontal plane. Theta_s = [m_1, m_2, m_3, k, beta] (the 5 entries of
// the 4.6 nominal [0.5, 0.5, 0.5, 2, 1]).
PlanarPccParams planar3_exp_params() {
  PlanarPccParams p;
  p.segments.assign(3, PccSegment{0.125, 0.02, 0.080, 0.75, 0.2});
  return p;
}

// 2.5.1 follower as the augmented (RPPR) model: three segments L 1 m, m 1 kg, k 0.5,
// d 0.2, tip mass 0.05 kg, horizontal. Theta = [m_1, m_2, m_3, m_e, k, d] (2.5.3).
AugmentedParams augmented3_sim_params() {
  AugmentedParams p;
  p.segments.assign(3, PccSegment{1.0, 0.0, 1.0, 0.5, 0.2});
  p.tip_mass = 0.05;
  return p;
}

// 2.5.1: three segments of 1 m, 1 kg, each six rigid links with joints k 3 Nm/rad,
// d 1.2 Nms/rad (equivalent segment k 0.5, d 0.2), horizontal. Link masses are m/6
// (the text's "0.083 kg" contradicts the 1 kg segments; 1/6 kg keeps the segment mass).
FemPlantParams fem3_sim_params() {
  FemPlantParams p;
  p.segments.assign(3, PccSegment{1.0, 0.0, 1.0, 0.0, 0.0});
  p.links_per_segment = 6;
  p.joint_stiffness = 3.0;
  p.joint_damping = 1.2;
  return p;
}

const std::vector<std::string>& list_presets() {
  static const std::vector<std::string> names{"elbow2_sim",      "elbow2_exp",     "elbow3_sim",
                                              "planar3_sim",     "planar3_exp",    "spatial2_sim",
                                              "spatial2_sim_cv", "augmented3_sim", "fem3_sim"};
  return names;
}

std::unique_ptr<Model> make_preset(std::string_view name) {
  if (name == "elbow2_sim") return std::make_unique<Elbow2>("elbow2_sim", elbow2_sim_params());
  if (name == "elbow2_exp") return std::make_unique<Elbow2>("elbow2_exp", elbow2_exp_params());
  if (name == "elbow3_sim") return std::make_unique<Elbow3>("elbow3_sim", elbow3_sim_params());
  if (name == "spatial2_sim") return std::make_unique<SpatialPcc>("spatial2_sim", spatial2_sim_params());
  if (name == "spatial2_sim_cv") return std::make_unique<SpatialPcc>("spatial2_sim_cv", spatial2_sim_cv_params());
  if (name == "planar3_sim") return std::make_unique<PlanarPcc>("planar3_sim", planar3_sim_params());
  if (name == "planar3_exp") return std::make_unique<PlanarPcc>("planar3_exp", planar3_exp_params());
  if (name == "augmented3_sim") return std::make_unique<Augmented>("augmented3_sim", augmented3_sim_params());
  if (name == "fem3_sim") return std::make_unique<FemPlant>("fem3_sim", fem3_sim_params());
  std::string known;
  for (const auto& n : list_presets()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset '" + std::string(name) + "' (known: " + known + ")");
}

std::optional<VecP> preset_nominal_theta(std::string_view name) {
  if (name == "elbow2_sim") return vec({1.0, 1.0, 1.0});                                        // 2.5.3 Theta_m(0)
  if (name == "elbow2_exp") return vec({0.05, 0.05, 0.001, 0.001});                             // 4.6 Theta_r^0
  if (name == "elbow3_sim") return vec({0.5, 0.5});                                             // 4.5 Theta_r^0
  if (name == "spatial2_sim" || name == "spatial2_sim_cv") return vec({1.25, 1.0, 0.5, 0.75});  // 4.5 Theta_s^0
  if (name == "planar3_sim") return vec({4.0, 4.0, 4.0, 0.5, 1.0});                             // 3.4.1 Theta_0
  if (name == "planar3_exp") return vec({0.5, 0.5, 0.5, 2.0, 1.0});                             // 4.6 Theta_s^0
  if (name == "augmented3_sim") return vec({1, 1, 1, 1, 1, 1});                                 // 2.5.3 Theta_s(0)
  return std::nullopt;
}

}  // namespace teleop::model
