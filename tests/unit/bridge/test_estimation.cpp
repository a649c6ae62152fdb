// Configuration estimation from motion capture against the emulated rig's truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/emulators/pneumatic_plant.hpp"
#include "teleop/emulators/rig_geometry.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
namespace bn = teleop::bridge::natnet;

namespace {

tb::PlanarEstimatorConfig planar_config(const em::RigGeometry& g, int segments) {
  tb::PlanarEstimatorConfig c;
  for (int k = 0; k <= segments; ++k) c.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
  return c;
}

tb::SpatialEstimatorConfig spatial_config(int segments) {
  tb::SpatialEstimatorConfig c;
  for (int k = 0; k <= segments; ++k) c.rigid_bodies.push_back(em::rigid_body_id(k));
  return c;
}

}  // namespace

TEST(PlanarCurvature, DotProductFormulaRecoversArcAngle) {
  // Straight: lateral marker perpendicular to the chord -> 90 degrees -> q = 0.
  EXPECT_NEAR(tb::planar_curvature({0, 1, 0}, {0, 0, 0}, {1, 0, 0}), 0.0, 1e-12);
  em::RigGeometry g;
  for (double q = -2.8; q <= 2.8; q += 0.1) {
    bn::FrameOfData f;
    const double qs[1] = {q};
    em::planar_frame(g, qs, f);
    const auto* a = f.find_marker(em::lateral_marker_id(g, 0));
    const auto* b = f.find_marker(em::backbone_marker_id(g, 0));
    const auto* c = f.find_marker(em::backbone_marker_id(g, 1));
    auto v = [](const bn::LabeledMarker* m) { return Eigen::Vector3d(m->position[0], m->position[1], m->position[2]); };
    EXPECT_NEAR(tb::planar_curvature(v(a), v(b), v(c)), q, 1e-5) << q;
  }
}

TEST(PlanarEstimator, MatchesTruthForThreeSegmentsIncludingSigns) {
  em::RigGeometry g;
  g.base_position = {0.3, -0.2, 0.05};
  g.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  tb::ConfigurationEstimator est(planar_config(g, 3));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double q[3] = {u(rng), u(rng), u(rng)};
    bn::FrameOfData f;
    em::planar_frame(g, q, f);
    est.update(f, trial * 1.0);  // 1 s apart: no velocity smoothing, raw measurement
    const auto& e = est.estimate(trial * 1.0);
    ASSERT_EQ(e.status, tb::EstimateStatus::kFresh);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.q[i], q[i], 1e-4) << trial << " segment " << i;
  }
}

TEST(PlanarEstimator, LateralMarkersOnTheRightFlipTheSign) {
  em::RigGeometry g;
  g.lateral_offset_m = -0.03;  // markers on the other side
  auto cfg = planar_config(g, 2);
  cfg.lateral_side = -1;
  tb::ConfigurationEstimator est(cfg);
  const double q[2] = {0.8, -0.5};
  bn::FrameOfData f;
  em::planar_frame(g, q, f);
  est.update(f, 0.0);
  EXPECT_NEAR(est.estimate(0.0).q[0], 0.8, 1e-4);
  EXPECT_NEAR(est.estimate(0.0).q[1], -0.5, 1e-4);
}

TEST(PlanarEstimator, SwappedLabelsFailTheCrossProductCheck) {
  em::RigGeometry g;
  auto cfg = planar_config(g, 1);
  cfg.lateral_side = -1;  // claims right, markers are left
  tb::ConfigurationEstimator est(cfg);
  const double q[1] = {0.4};
  bn::FrameOfData f;
  em::planar_frame(g, q, f);
  est.update(f, 0.0);
  EXPECT_EQ(est.estimate(0.0).status, tb::EstimateStatus::kNone);
  EXPECT_EQ(est.estimate(0.0).rejected, 1u);
}

TEST(PlanarEstimator, OcclusionHoldsThenGoesStale) {
  em::RigGeometry g;
  tb::EstimatorTiming timing;
  timing.hold_s = 0.1;
  tb::ConfigurationEstimator est(planar_config(g, 1), timing);
  const double q[1] = {0.6};
  bn::FrameOfData f;
  em::planar_frame(g, q, f);
  est.update(f, 1.0);
  f.labeled_markers[1].occluded = true;
  est.update(f, 1.01);
  EXPECT_EQ(est.estimate(1.05).status, tb::EstimateStatus::kHeld);
  EXPECT_NEAR(est.estimate(1.05).q[0], 0.6, 1e-4);
  EXPECT_EQ(est.estimate(1.2).status, tb::EstimateStatus::kStale);
  f.labeled_markers[1].occluded = false;
  est.update(f, 1.21);
  EXPECT_EQ(est.estimate(1.21).status, tb::EstimateStatus::kFresh);
}

TEST(PlanarEstimator, AlphaBetaVelocityConvergesOnARamp) {
  em::RigGeometry g;
  tb::ConfigurationEstimator est(planar_config(g, 1));
  const double rate = 0.5, dt = 1.0 / 120.0;
  for (int k = 0; k < 240; ++k) {
    const double q[1] = {-0.5 + rate * k * dt};
    bn::FrameOfData f;
    em::planar_frame(g, q, f);
    est.update(f, k * dt);
  }
  const auto& e = est.estimate(239 * dt);
  EXPECT_NEAR(e.qdot[0], rate, 0.01);
  EXPECT_NEAR(e.q[0], -0.5 + rate * 239 * dt, 1e-3);
}

// Between 120 Hz frames the control loop asks at 1 kHz: q_now follows a ramp (no staircase),
// stops after extrapolate_s, and equals q with extrapolation off.
TEST(PlanarEstimator, QNowCarriesTheEstimateToTheTimeAskedWithinTheExtrapolationLimit) {
  em::RigGeometry g;
  tb::EstimatorTiming timing;
  tb::ConfigurationEstimator est(planar_config(g, 1), timing);
  timing.extrapolate_s = 0;
  tb::ConfigurationEstimator flat(planar_config(g, 1), timing);
  const double rate = 0.5, dt = 1.0 / 120.0;
  double worst = 0, worst_flat = 0;
  int k = 0;
  for (; k < 240; ++k) {
    const double q[1] = {-0.5 + rate * k * dt};
    bn::FrameOfData f;
    em::planar_frame(g, q, f);
    est.update(f, k * dt);
    flat.update(f, k * dt);
    if (k < 120) continue;
    for (int ms = 0; ms < 8; ++ms) {  // the loop's ticks until the next frame
      const double t = k * dt + ms * 1e-3, truth = -0.5 + rate * t;
      worst = std::max(worst, std::abs(est.estimate(t).q_now[0] - truth));
      worst_flat = std::max(worst_flat, std::abs(flat.estimate(t).q_now[0] - truth));
      EXPECT_EQ(flat.estimate(t).q_now[0], flat.estimate(t).q[0]);
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(worst_flat, 0.5 * rate * 7e-3) << "the staircase the extrapolation removes";
  // A frame late: carried on by at most extrapolate_s (0.025 s), then held.
  const double last = (k - 1) * dt;
  const auto& e = est.estimate(last + 0.1);
  EXPECT_NEAR(e.q_now[0] - e.q[0], 0.025 * e.qdot[0], 1e-12);
}

TEST(PlanarEstimator, TracksThePneumaticPlantTruthWithMarkerNoise) {
  em::PneumaticPlantConfig pc;
  em::PneumaticPlant plant(pc);
  em::RigGeometry g;
  tb::ConfigurationEstimator est(planar_config(g, 3));
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.0002f);  // 0.2 mm, a good Motive calibration
  const std::uint16_t duty[6] = {8000, 0, 0, 5000, 3000, 0};
  double worst = 0, sum_sq = 0;
  int samples = 0;
  for (int k = 0; k < 1200; ++k) {  // 1.2 s; frames at ~120 Hz
    plant.step(0.001, duty);
    if (k % 8 != 0) continue;
    bn::FrameOfData f;
    em::planar_frame(g, plant.curvature(), f);
    for (std::uint16_t i = 0; i < f.labeled_marker_count; ++i)
      for (auto& x : f.labeled_markers[i].position) x += noise(rng);
    est.update(f, k * 0.001);
    if (k > 200) {
      const auto& e = est.estimate(k * 0.001);
      for (int i = 0; i < 3; ++i) {
        const double err = e.q[i] - plant.curvature()[i];
        worst = std::max(worst, std::abs(err));
        sum_sq += err * err;
        ++samples;
      }
    }
  }
  // 0.2 mm noise over the 30 mm lateral lever: ~0.007 rad per marker, doubled by the
  // formula's factor 2, partly smoothed by the alpha-beta filter.
  EXPECT_LT(std::sqrt(sum_sq / samples), 0.015);
  EXPECT_LT(worst, 0.06);
  EXPECT_GT(std::abs(plant.curvature()[0]), 0.3) << "plant did not move; the test would be vacuous";
}

TEST(ThetaPhi, RecoversSegmentRotation) {
  for (double th : {0.2, 1.0, 2.5}) {
    for (double ph : {-2.0, 0.0, 0.7, 3.0}) {
      const Eigen::Matrix3d r = em::pcc_segment(th, ph, 1.0).linear();
      const Eigen::Vector2d tp = tb::theta_phi_from_rotation(r, 0.0);
      EXPECT_NEAR(tp[0], th, 1e-9);
      EXPECT_NEAR(std::remainder(tp[1] - ph, 2 * M_PI), 0.0, 1e-9);
    }
  }
}

TEST(SpatialEstimator, MatchesTruthFromRigidBodyFrames) {
  em::RigGeometry g;
  g.segment_length_m = 1.0;
  g.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // pointing down
  tb::ConfigurationEstimator est(spatial_config(2));
  const double q[4] = {M_PI / 6, -M_PI / 6, M_PI / 12, M_PI / 6};  // 4.5's q_s(0)
  bn::FrameOfData f;
  em::spatial_frame(g, q, f);
  est.update(f, 0.0);
  const auto& e = est.estimate(0.0);
  ASSERT_EQ(e.status, tb::EstimateStatus::kFresh);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(e.q[i], q[i], 1e-5) << i;
}

TEST(SpatialEstimator, ThetaStaysContinuousThroughStraight) {
  em::RigGeometry g;
  tb::ConfigurationEstimator est(spatial_config(1));
  double prev = 0.3;
  for (int k = 0; k <= 60; ++k) {
    const double theta = 0.3 - 0.01 * k;  // 0.3 -> -0.3 in the same bending plane
    const double q[2] = {theta, 0.4};
    bn::FrameOfData f;
    em::spatial_frame(g, q, f);
    est.update(f, k * 0.5);
    const auto& e = est.estimate(k * 0.5);
    EXPECT_NEAR(e.q[0], theta, 1e-4) << k;
    if (std::abs(theta) > 0.02) {
      EXPECT_NEAR(std::remainder(e.q[1] - 0.4, 2 * M_PI), 0.0, 1e-3) << k;
    }
    EXPECT_LT(std::abs(e.q[0] - prev), 0.02);
    prev = e.q[0];
  }
}

TEST(SpatialEstimator, UntrackedBodyIsHeld) {
  tb::ConfigurationEstimator est(spatial_config(1));
  em::RigGeometry g;
  const double q[2] = {0.5, 0.1};
  bn::FrameOfData f;
  em::spatial_frame(g, q, f);
  est.update(f, 0.0);
  f.rigid_bodies[1].tracked = false;
  est.update(f, 0.01);
  EXPECT_EQ(est.estimate(0.02).status, tb::EstimateStatus::kHeld);
}

namespace {

tb::SpatialEstimatorConfig bend_vector_config(int segments) {
  tb::SpatialEstimatorConfig c = spatial_config(segments);
  c.chart = teleop::model::PccChart::kBendVector;
  return c;
}

// The rig's frames for a bend-vector configuration: the emulator takes (theta, phi), and a
// straight segment's phi does not matter to its frames.
void bend_vector_frame(const em::RigGeometry& g, const std::vector<double>& qv, bn::FrameOfData& f) {
  std::vector<double> qa(qv.size());
  for (std::size_t i = 0; i + 1 < qv.size(); i += 2) {
    const auto a =
        teleop::model::bend_angles_from_vector({Eigen::Vector2d(qv[i], qv[i + 1]), Eigen::Vector2d::Zero()}, 0.3);
    qa[i] = a.q[0];
    qa[i + 1] = a.q[1];
  }
  em::spatial_frame(g, qa, f);
}

}  // namespace

TEST(BendVector, RecoversTheRotationVectorOfTheSegment) {
  for (double u : {-2.5, -0.7, -1e-9, 0.0, 3e-7, 0.4, 2.9}) {
    for (double v : {-1.9, -1e-6, 0.0, 1e-10, 0.6, 2.0}) {
      const Eigen::Vector3d w(-v, u, 0.0);  // the rotation vector of the whole segment (s = 1)
      if (w.norm() >= M_PI) continue;       // the log map is unique below pi
      const Eigen::Matrix3d r =
          w.norm() > 0 ? Eigen::Matrix3d(Eigen::AngleAxisd(w.norm(), w.normalized())) : Eigen::Matrix3d::Identity();
      const Eigen::Vector2d b = tb::bend_vector_from_rotation(r);
      EXPECT_NEAR(b[0], u, 1e-12 * (1.0 + std::abs(u))) << u << " " << v;
      EXPECT_NEAR(b[1], v, 1e-12 * (1.0 + std::abs(v))) << u << " " << v;
      // The model's segment rotation is the same one: (theta, phi) -> Rz(phi) Ry(theta) Rz(-phi).
      const double th = std::hypot(u, v), ph = std::atan2(v, u);
      EXPECT_LT((em::pcc_segment(th, ph, 1.0).linear() - r).norm(), 1e-12);
    }
  }
  const Eigen::Vector2d z = tb::bend_vector_from_rotation(Eigen::Matrix3d::Identity());
  EXPECT_EQ(z[0], 0.0);
  EXPECT_EQ(z[1], 0.0);
}

TEST(SpatialEstimator, BendVectorMatchesTruthFromRigidBodyFrames) {
  em::RigGeometry g;
  g.segment_length_m = 1.0;
  g.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // pointing down
  tb::ConfigurationEstimator est(bend_vector_config(2));
  // 4.5's q_s(0) in the bend-vector chart, then a straight and a half-straight robot.
  teleop::model::VecQ qa(4), qd0 = teleop::model::VecQ::Zero(4), qv, qdv;
  qa << M_PI / 6, -M_PI / 6, M_PI / 12, M_PI / 6;
  teleop::model::bend_vector_state(qa, qd0, qv, qdv);
  const std::vector<std::vector<double>> cases{
      {qv[0], qv[1], qv[2], qv[3]}, {0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, -1.2, 0.5}, {1e-6, -2e-6, 0.0, 0.0}};
  double t = 0.0;
  for (const auto& q : cases) {
    bn::FrameOfData f;
    bend_vector_frame(g, q, f);
    est.update(f, t);  // 1 s apart: no velocity smoothing, raw measurement
    const auto& e = est.estimate(t);
    ASSERT_EQ(e.status, tb::EstimateStatus::kFresh);
    // Float quaternions on the wire: ~1e-7 per frame.
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(e.q[i], q[static_cast<std::size_t>(i)], 2e-6) << t << " " << i;
    t += 1.0;
  }
}

// A segment passing straight through theta = 0 (its bending plane flips by pi there): the
// bend vector moves along a straight line at constant rate, and the estimate follows it with
// the right velocity, with no branch choice or hint.
TEST(SpatialEstimator, BendVectorContinuousAcrossStraightWithVelocity) {
  em::RigGeometry g;
  tb::ConfigurationEstimator est(bend_vector_config(2));
  const double dt = 1.0 / 120.0;
  const Eigen::Vector2d rate1(-0.6, -0.4), rate2(0.3, -0.5);   // rad/s
  const Eigen::Vector2d start1(0.3, 0.2), start2(-0.25, 0.1);  // segment 1 is straight at t = 0.5 s
  double worst = 0.0, at_straight = 1.0;
  bool crossed = false;
  for (int k = 0; k <= 120; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d b1 = start1 + rate1 * t, b2 = start2 + rate2 * t;
    bn::FrameOfData f;
    bend_vector_frame(g, {b1[0], b1[1], b2[0], b2[1]}, f);
    est.update(f, t);
    const auto& e = est.estimate(t);
    ASSERT_EQ(e.status, tb::EstimateStatus::kFresh);
    ASSERT_TRUE(e.q.allFinite() && e.qdot.allFinite()) << k;
    worst = std::max({worst, (e.q.head<2>() - b1).norm(), (e.q.segment<2>(2) - b2).norm()});
    if (b1.norm() < 1e-12) {  // k = 60: segment 1 exactly straight
      crossed = true;
      at_straight = e.q.head<2>().norm();
    }
    if (k > 60) {  // the alpha-beta tracker has converged on the ramp
      EXPECT_LT((e.qdot.head<2>() - rate1).norm(), 0.01) << k;
      EXPECT_LT((e.qdot.segment<2>(2) - rate2).norm(), 0.01) << k;
    }
  }
  ASSERT_TRUE(crossed) << "segment 1 never passed through straight; the test would be vacuous";
  std::printf("bend-vector estimate: |q_1| at straight %.3g rad, worst tracking error %.3g rad\n", at_straight, worst);
  EXPECT_LT(at_straight, 1e-3);
  EXPECT_LT(worst, 0.02);  // lag of the tracker while its velocity converges
}
