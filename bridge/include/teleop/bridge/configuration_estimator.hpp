// Follower configuration q, qdot from motion capture. Planar: curvature per segment from
// three labelled markers (2.6.1.2). Spatial: per segment from the rigid-body frames at its
// ends, R_rel = Rz(phi) Ry(theta) Rz(-phi) (4.2.1), either as (theta, phi) or as the bend
// vector theta (cos phi, sin phi) (model/pcc_chart.hpp). Velocity: alpha-beta tracker on the
// camera exposure times. Occlusion: hold the last estimate for hold_s, then report stale so
// the supervisor holds. Velocity noise: velocity_noise.hpp. update() does not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "teleop/bridge/natnet_types.hpp"
#include "teleop/bridge/velocity_noise.hpp"
#include "teleop/model/pcc_chart.hpp"
#include "teleop/model/types.hpp"

namespace teleop::bridge {

inline constexpr int kMaxEstimatedSegments = 12;

// One marker cluster at a segment end (index 0 = base). Marker ids are NatNet's 32-bit
// labelled-marker ids (model << 16 | marker).
struct PlanarCluster {
  std::int32_t backbone_marker{0};  // on the inextensible middle layer ("b")
  std::int32_t lateral_marker{0};   // offset perpendicular to the backbone ("a")
};

struct PlanarEstimatorConfig {
  std::vector<PlanarCluster> clusters;  // n_segments + 1
  // +1 if the lateral markers sit on the side curvature bends toward when q > 0
  // (left of the backbone, looking along it from the base, with z up); -1 otherwise.
  int lateral_side{+1};
  Eigen::Vector3d plane_normal{0, 0, 1};  // the table's normal in the mocap frame
};

struct SpatialEstimatorConfig {
  std::vector<std::int32_t> rigid_bodies;  // n_segments + 1, index 0 = base
  // Rotation from each rigid body's frame to the backbone frame (z along the tangent).
  std::vector<Eigen::Quaterniond> body_to_backbone;  // empty = identity
  // The chart of q the follower's model uses (spatial2_sim: kBendAngle, spatial2_sim_cv:
  // kBendVector). The bend vector needs no branch choice and no phi hint at straight.
  model::PccChart chart{model::PccChart::kBendAngle};
};

struct EstimatorTiming {
  double hold_s{0.1};    // keep the last estimate this long while markers are missing
  double alpha{0.5};     // alpha-beta position gain
  double beta{0.1};      // alpha-beta velocity gain (x dt)
  double max_dt_s{0.1};  // a longer gap restarts the velocity estimate
  // Plausibility gate (0 = off): a measurement further than this from the tracker's prediction
  // (per coordinate; spatial bend angles: theta only, phi is undefined near straight) is no
  // motion the arm can make between two frames (a relabelled or swapped marker). Such frames are
  // rejected; if they go on for hold_s the estimate is latched implausible (stale for good).
  double max_jump_rad{0};
  // The velocity-noise estimate (velocity_noise.hpp) averages over about this long.
  double noise_window_s{1.0};
  // q_now extrapolates the last estimate with its velocity to the time asked, by at most this
  // long (0: q_now = q, a staircase at the frame rate).
  double extrapolate_s{0.025};
};

enum class EstimateStatus : std::uint8_t { kNone, kFresh, kHeld, kStale };

struct ConfigurationEstimate {
  model::VecQ q;      // at stamp_s, the last frame's exposure
  model::VecQ q_now;  // q + qdot min(age_s, extrapolate_s): at the time estimate() was asked for
  model::VecQ qdot;
  EstimateStatus status{EstimateStatus::kNone};
  double stamp_s{0};          // exposure time of the last fresh measurement
  double age_s{0};            // now - stamp_s
  std::uint32_t rejected{0};  // frames whose markers failed the geometry check (or the jump gate)
  std::uint32_t jumps{0};     // of those, frames the plausibility gate rejected
  bool implausible{false};    // latched: jumps went on for hold_s (markers relabelled?); status stays stale
  int jump_index{-1};         // coordinate of q of the latest jump
  double jump_rad{0};         // its distance from the prediction
  // sqrt(E|n|^2) of qdot's noise n, from the tracker's residuals (velocity_noise.hpp), rad/s.
  double qdot_noise_std{0};
};

// Geometry, exposed for tests: q_i from a (lateral at start), b (backbone at start), c
// (backbone at end). (2.6.1.2): q = 2 (pi/2 - acos((a-b).(c-b) / (|a-b||c-b|))).
[[nodiscard]] double planar_curvature(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c) noexcept;

// (theta in [0, pi], phi) with Rz(phi) Ry(theta) Rz(-phi) = r; phi = phi_hint when theta ~ 0.
[[nodiscard]] Eigen::Vector2d theta_phi_from_rotation(const Eigen::Matrix3d& r, double phi_hint) noexcept;

// The bend vector (theta cos phi, theta sin phi) of r = exp([(-theta_y, theta_x, 0)]x): the
// rotation vector w of r's log map gives (w_y, -w_x), unique for rotation angles below pi. A
// twist about the tangent (w_z, none in PCC kinematics: marker noise or misalignment) is dropped.
[[nodiscard]] Eigen::Vector2d bend_vector_from_rotation(const Eigen::Matrix3d& r) noexcept;

class ConfigurationEstimator {
 public:
  explicit ConfigurationEstimator(PlanarEstimatorConfig cfg, EstimatorTiming timing = {});
  explicit ConfigurationEstimator(SpatialEstimatorConfig cfg, EstimatorTiming timing = {});

  [[nodiscard]] int dof() const noexcept { return dof_; }

  // Feeds one frame measured at exposure time t_s (host clock).
  void update(const natnet::FrameOfData& frame, double t_s) noexcept;
  // The estimate as of now_s (ages it; held -> stale after hold_s).
  [[nodiscard]] const ConfigurationEstimate& estimate(double now_s) noexcept;

 private:
  bool measure_planar(const natnet::FrameOfData& f, model::VecQ& q) noexcept;
  bool measure_spatial(const natnet::FrameOfData& f, double t_s, model::VecQ& q) noexcept;

  bool planar_;
  PlanarEstimatorConfig planar_cfg_;
  SpatialEstimatorConfig spatial_cfg_;
  EstimatorTiming timing_;
  int dof_{0};
  ConfigurationEstimate est_;
  model::VecQ meas_;
  model::VecQ resid_;  // the tracker's residuals of the last update
  VelocityNoise noise_;
  model::VecQ last_meas_, prev_meas_;  // raw measurements, for branch selection
  double last_meas_t_{0}, prev_meas_t_{0};
  bool have_{false};
  bool have_two_{false};
  bool last_frame_ok_{false};
  bool jump_streak_{false};  // every frame since jump_since_ failed the gate
  double jump_since_{0};
};

}  // namespace teleop::bridge
