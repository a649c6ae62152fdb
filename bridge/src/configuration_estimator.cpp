#include "teleop/bridge/configuration_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::bridge {

namespace {

Eigen::Vector3d to_vec(const std::array<float, 3>& p) { return {p[0], p[1], p[2]}; }

double wrap_near(double angle, double ref) noexcept { return ref + std::remainder(angle - ref, 2.0 * M_PI); }

}  // namespace

double planar_curvature(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) noexcept {
  const Eigen::Vector3d u = a - b;
  const Eigen::Vector3d w = c - b;
  const double denom = u.norm() * w.norm();
  if (!(denom > 0)) return std::nan("");
  const double cosang = std::clamp(u.dot(w) / denom, -1.0, 1.0);
  return 2.0 * (M_PI / 2.0 - std::acos(cosang));  // (2.6.1.2)
}

Eigen::Vector2d theta_phi_from_rotation(const Eigen::Matrix3d& r, double phi_hint) noexcept {
  // Rz(phi) Ry(theta) Rz(-phi) e_z = [cos phi sin theta, sin phi sin theta, cos theta].
  const double s = std::hypot(r(0, 2), r(1, 2));
  const double theta = std::atan2(s, r(2, 2));
  const double phi = s > 1e-6 ? std::atan2(r(1, 2), r(0, 2)) : phi_hint;
  return {theta, phi};
}

Eigen::Vector2d bend_vector_from_rotation(const Eigen::Matrix3d& r) noexcept {
  // Log map through the unit quaternion (Eigen converts stably near any angle): with
  // q = (cos(a/2), sin(a/2) k) and w >= 0, the rotation vector is a k = 2 atan2(|v|, w) v / |v|.
  Eigen::Quaterniond q(r);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double n = q.vec().norm();
  // 2 atan2(n, w) / n -> 2 / w as n -> 0 (the relative error of the limit is n^2 / (3 w^2)).
  const double f = n > 1e-8 ? 2.0 * std::atan2(n, q.w()) / n : 2.0 / q.w();
  const Eigen::Vector3d w = f * q.vec();
  return {w.y(), -w.x()};
}

ConfigurationEstimator::ConfigurationEstimator(PlanarEstimatorConfig cfg, EstimatorTiming timing)
    : planar_(true),
      planar_cfg_(std::move(cfg)),
      timing_(timing),
      noise_(timing.alpha, timing.beta, timing.noise_window_s) {
  if (planar_cfg_.clusters.size() < 2 || planar_cfg_.clusters.size() > kMaxEstimatedSegments + 1)
    throw std::invalid_argument("planar estimator: clusters must number segments + 1 (2..13)");
  if (planar_cfg_.lateral_side != 1 && planar_cfg_.lateral_side != -1)
    throw std::invalid_argument("planar estimator: lateral_side must be +1 or -1");
  dof_ = static_cast<int>(planar_cfg_.clusters.size()) - 1;
  est_.q.setZero(dof_);
  est_.q_now.setZero(dof_);
  est_.qdot.setZero(dof_);
  meas_.setZero(dof_);
  resid_.setZero(dof_);
  last_meas_.setZero(dof_);
  prev_meas_.setZero(dof_);
}

ConfigurationEstimator::ConfigurationEstimator(SpatialEstimatorConfig cfg, EstimatorTiming timing)
    : planar_(false),
      spatial_cfg_(std::move(cfg)),
      timing_(timing),
      noise_(timing.alpha, timing.beta, timing.noise_window_s) {
  const std::size_t n = spatial_cfg_.rigid_bodies.size();
  if (n < 2 || n > kMaxEstimatedSegments + 1)
    throw std::invalid_argument("spatial estimator: rigid_bodies must number segments + 1 (2..13)");
  if (!spatial_cfg_.body_to_backbone.empty() && spatial_cfg_.body_to_backbone.size() != n)
    throw std::invalid_argument("spatial estimator: body_to_backbone must be empty or one per rigid body");
  dof_ = 2 * (static_cast<int>(n) - 1);
  est_.q.setZero(dof_);
  est_.q_now.setZero(dof_);
  est_.qdot.setZero(dof_);
  meas_.setZero(dof_);
  resid_.setZero(dof_);
  last_meas_.setZero(dof_);
  prev_meas_.setZero(dof_);
}

bool ConfigurationEstimator::measure_planar(const natnet::FrameOfData& f, model::VecQ& q) noexcept {
  const auto& cl = planar_cfg_.clusters;
  const Eigen::Vector3d n = planar_cfg_.plane_normal.normalized();
  for (int i = 0; i < dof_; ++i) {
    const auto* a = f.find_marker(cl[i].lateral_marker);
    const auto* b = f.find_marker(cl[i].backbone_marker);
    const auto* c = f.find_marker(cl[i + 1].backbone_marker);
    if (!a || !b || !c || a->occluded || b->occluded || c->occluded) return false;
    // The text assumes the markers lie in the table plane: project them onto it.
    auto flat = [&](const natnet::LabeledMarker* m) {
      const Eigen::Vector3d p = to_vec(m->position);
      return Eigen::Vector3d(p - n.dot(p) * n);
    };
    const Eigen::Vector3d pa = flat(a), pb = flat(b), pc = flat(c);
    const double qi = planar_curvature(pa, pb, pc);
    // The dot product alone cannot tell which side a sits on; the cross product can. A
    // disagreement with the configured side means swapped labels or |q| > pi: reject.
    const double side = n.dot((pc - pb).cross(pa - pb));
    if (!std::isfinite(qi) || side * planar_cfg_.lateral_side <= 0) return false;
    q[i] = planar_cfg_.lateral_side * qi;
  }
  return true;
}

bool ConfigurationEstimator::measure_spatial(const natnet::FrameOfData& f, double t_s, model::VecQ& q) noexcept {
  const auto& ids = spatial_cfg_.rigid_bodies;
  Eigen::Matrix3d prev = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto* rb = f.find_rigid_body(ids[k]);
    if (!rb || !rb->tracked) return false;
    Eigen::Quaterniond qb(rb->orientation[3], rb->orientation[0], rb->orientation[1], rb->orientation[2]);
    if (!(qb.norm() > 0.5)) return false;
    qb.normalize();
    if (!spatial_cfg_.body_to_backbone.empty()) qb = qb * spatial_cfg_.body_to_backbone[k];
    const Eigen::Matrix3d r = qb.toRotationMatrix();
    if (k > 0) {
      const int i = static_cast<int>(k) - 1;
      // (4.2.1): consecutive backbone frames differ by Rz(phi) Ry(theta) Rz(-phi).
      const Eigen::Matrix3d rel = prev.transpose() * r;
      if (spatial_cfg_.chart == model::PccChart::kBendVector) {
        // rel = exp of the rotation vector (-theta_y, theta_x, 0): unique, continuous through
        // straight, so no branch choice or phi hint.
        const Eigen::Vector2d b = bend_vector_from_rotation(rel);
        q[2 * i] = b[0];
        q[2 * i + 1] = b[1];
        prev = r;
        continue;
      }
      // Extrapolate theta from the last two measurements: at a zero crossing the last value
      // alone (~0) cannot tell which branch continues the motion.
      double theta_prev = have_ ? last_meas_[2 * i] : 0.0;
      if (have_two_ && last_meas_t_ > prev_meas_t_) {
        theta_prev += (last_meas_[2 * i] - prev_meas_[2 * i]) * (t_s - last_meas_t_) / (last_meas_t_ - prev_meas_t_);
      }
      const double phi_prev = have_ ? last_meas_[2 * i + 1] : 0.0;
      const Eigen::Vector2d tp = theta_phi_from_rotation(rel, phi_prev);
      // (theta, phi) and (-theta, phi + pi) are the same bend. Take the one nearer the last
      // estimate (phi weighted by theta, as it matters less the straighter the segment), so
      // a segment passing through theta = 0 keeps a continuous, signed theta.
      double theta = tp[0];
      double phi = have_ ? wrap_near(tp[1], phi_prev) : tp[1];
      if (have_) {
        const double phi_b = wrap_near(tp[1] + M_PI, phi_prev);
        auto dist = [&](double th, double ph) {
          return (th - theta_prev) * (th - theta_prev) + std::abs(th * theta_prev) * (ph - phi_prev) * (ph - phi_prev);
        };
        if (dist(-theta, phi_b) < dist(theta, phi)) {
          theta = -theta;
          phi = phi_b;
        }
      }
      q[2 * i] = theta;
      q[2 * i + 1] = phi;
    }
    prev = r;
  }
  return true;
}

void ConfigurationEstimator::update(const natnet::FrameOfData& frame, double t_s) noexcept {
  if (est_.implausible) {  // latched: a relabelled rig is not trusted again in this session
    last_frame_ok_ = false;
    ++est_.rejected;
    noise_.break_sequence();
    return;
  }
  const bool ok = planar_ ? measure_planar(frame, meas_) : measure_spatial(frame, t_s, meas_);
  last_frame_ok_ = ok;
  if (!ok) {
    ++est_.rejected;
    noise_.break_sequence();
    return;
  }
  const double dt = t_s - est_.stamp_s;
  // The gate compares with the prediction between consecutive frames (dt <= max_dt_s), and
  // through a streak of rejected frames (which would otherwise age into a restart that accepts
  // the relabelled markers); after a real gap (dropped frames) the arm may have moved anyway.
  if (timing_.max_jump_rad > 0 && have_ && dt > 0 && (dt <= timing_.max_dt_s || jump_streak_)) {
    const double h = std::min(dt, timing_.max_dt_s);
    double worst = 0;
    int worst_i = -1;
    for (int i = 0; i < dof_; ++i) {
      if (!planar_ && spatial_cfg_.chart == model::PccChart::kBendAngle && i % 2 == 1) continue;
      const double r = std::abs(meas_[i] - (est_.q[i] + h * est_.qdot[i]));
      if (r > worst) {
        worst = r;
        worst_i = i;
      }
    }
    if (worst > timing_.max_jump_rad) {
      if (!jump_streak_) jump_since_ = t_s;
      jump_streak_ = true;
      ++est_.jumps;
      ++est_.rejected;
      est_.jump_index = worst_i;
      est_.jump_rad = worst;
      last_frame_ok_ = false;
      noise_.break_sequence();
      if (t_s - jump_since_ >= timing_.hold_s) est_.implausible = true;
      return;
    }
  }
  jump_streak_ = false;
  if (!have_ || !(dt > 0) || dt > timing_.max_dt_s) {
    est_.q = meas_;
    est_.qdot.setZero(dof_);
    noise_.break_sequence();
  } else {
    // Alpha-beta tracker: predict with the velocity, correct by the residual.
    for (int i = 0; i < dof_; ++i) {
      const double pred = est_.q[i] + dt * est_.qdot[i];
      const double r = meas_[i] - pred;
      resid_[i] = r;
      est_.q[i] = pred + timing_.alpha * r;
      est_.qdot[i] += timing_.beta / dt * r;
    }
    noise_.update(resid_, dt);
    est_.qdot_noise_std = noise_.std_dev();
  }
  if (have_) {
    prev_meas_ = last_meas_;
    prev_meas_t_ = last_meas_t_;
    have_two_ = true;
  }
  last_meas_ = meas_;
  last_meas_t_ = t_s;
  have_ = true;
  est_.stamp_s = t_s;
  est_.age_s = 0;
  est_.status = EstimateStatus::kFresh;
}

const ConfigurationEstimate& ConfigurationEstimator::estimate(double now_s) noexcept {
  if (!have_) {
    est_.q_now = est_.q;
    return est_;
  }
  est_.age_s = now_s - est_.stamp_s;
  // Frames come at ~120 Hz, the control loop runs at 1 kHz: without this the law (and through
  // the peer, the leader's force) would see a staircase stepping at the frame rate. It also
  // makes up for the exposure-to-now latency.
  est_.q_now = est_.q + std::clamp(est_.age_s, 0.0, timing_.extrapolate_s) * est_.qdot;
  if (est_.age_s > timing_.hold_s || est_.implausible) {
    est_.status = EstimateStatus::kStale;
  } else {
    est_.status = last_frame_ok_ ? EstimateStatus::kFresh : EstimateStatus::kHeld;
  }
  return est_;
}

}  // namespace teleop::bridge
