// The discrete-time-consistent law: the ball inclusion of the implicit robust terms, and the
// implicit step against the closed forms of DISCRETE_TIME (scalar damping, saturation width
// from h), its continuous-time limit, and closed loops that the explicit law cannot hold.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "planar_arm.hpp"
#include "teleop/control/ball_inclusion.hpp"
#include "teleop/control/implicit_step.hpp"
#include "teleop/control/task_space_law.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop;
using model::VecP;
using model::VecQ;
using model::VecX;
using MatP = model::Mat<model::kMaxParams, model::kMaxParams>;
using Eig = Eigen::SelfAdjointEigenSolver<MatP>;

namespace {

MatP random_psd(std::mt19937& rng, int k, int rank) {
  std::normal_distribution<double> n(0.0, 1.0);
  MatP B(k, rank);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < rank; ++j) B(i, j) = n(rng);
  MatP G = B * B.transpose();
  return G;
}

}  // namespace

TEST(BallInclusion, ScalarIsASaturationWhoseWidthComesFromG) {
  // lam = -gamma sigma / max(|sigma|, eps), sigma = sigma* + g lam: inside while
  // |sigma*| <= eps + gamma g, there lam = -gamma sigma* / (eps + gamma g).
  const double g = 0.3, gamma = 2.0;
  for (double eps : {0.0, 0.05}) {
    for (double ss : {-2.0, -0.61, -0.2, 0.0, 0.1, 0.64, 3.0}) {
      MatP G(1, 1);
      G(0, 0) = g;
      Eig eig(G);
      VecP sig_star(1), lam, sig;
      sig_star[0] = ss;
      const auto r = control::solve_ball_inclusion<model::kMaxParams>(eig, sig_star, gamma, eps, lam, sig);
      const double width = eps + gamma * g;
      if (std::abs(ss) <= width) {
        EXPECT_TRUE(r.inside) << ss;
        EXPECT_NEAR(lam[0], -gamma * ss / width, 1e-12) << ss;
        EXPECT_NEAR(sig[0], ss * eps / width, 1e-12) << ss;
      } else {
        EXPECT_FALSE(r.inside) << ss;
        EXPECT_NEAR(lam[0], -gamma * std::copysign(1.0, ss), 1e-12) << ss;
        EXPECT_NEAR(sig[0], ss - gamma * g * std::copysign(1.0, ss), 1e-12) << ss;
      }
    }
  }
}

TEST(BallInclusion, SolvesTheInclusionForRandomGAndArguments) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int reached = 0, outside = 0, layer = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int k = 1 + trial % 5;
    const int rank = 1 + (trial / 5) % k;  // rank-deficient G too (the regressor's Y^T W^-1 Y)
    const MatP G = random_psd(rng, k, rank);
    Eig eig(G);
    // sigma* in the range of G, as Y^T s is in the range of Y^T.
    VecP x(k);
    for (int i = 0; i < k; ++i) x[i] = u(rng);
    const VecP sig_star = G * x * std::pow(10.0, 2.0 * u(rng));
    const double gamma = std::pow(10.0, u(rng)), eps = (trial % 3 == 0) ? 0.0 : 0.1 * std::abs(u(rng));
    VecP lam, sig;
    const auto r = control::solve_ball_inclusion<model::kMaxParams>(eig, sig_star, gamma, eps, lam, sig);
    const VecP resid = sig - (sig_star + G * lam);
    ASSERT_LT(resid.norm(), 1e-9 * (1.0 + sig_star.norm())) << trial;
    ASSERT_LE(lam.norm(), gamma * (1.0 + 1e-12)) << trial;
    const double sn = sig.norm();
    if (sn > eps * (1.0 + 1e-9) && sn > 1e-9 * sig_star.norm()) {
      ++outside;
      EXPECT_FALSE(r.inside);
      EXPECT_LT((lam + gamma * sig / sn).norm(), 1e-8 * gamma) << trial;
    } else if (eps > 0.0) {
      ++layer;
      EXPECT_LT((lam + gamma / eps * sig).norm(), 1e-8 * gamma) << trial;
    } else {
      ++reached;  // set-valued law: the step reaches sigma = 0 with ||lam|| <= gamma
      EXPECT_TRUE(r.inside);
    }
  }
  // The sample covers all three branches.
  EXPECT_GT(reached, 10);
  EXPECT_GT(outside, 10);
  EXPECT_GT(layer, 10);
}

TEST(BallInclusion, ZeroGainOrZeroArgumentGivesZero) {
  MatP G = MatP::Identity(3, 3);
  Eig eig(G);
  VecP s(3), lam, sig;
  s << 1, 2, 3;
  (void)control::solve_ball_inclusion<model::kMaxParams>(eig, s, 0.0, 0.0, lam, sig);
  EXPECT_EQ(lam.norm(), 0.0);
  EXPECT_EQ((sig - s).norm(), 0.0);
  s.setZero();
  (void)control::solve_ball_inclusion<model::kMaxParams>(eig, s, 1.0, 0.0, lam, sig);
  EXPECT_EQ(lam.norm(), 0.0);
  EXPECT_TRUE(lam.allFinite());
}

namespace {
// One inertia m driven by the implicit step with only -K s (v = 0, a = 0): the closed form
// of DISCRETE_TIME 2 is s+ = m0 s / (m0 + h K) for the prediction, and the plant follows it
// exactly when m0 = m.
struct Scalar {
  model::Data nom;
  VecQ qdot, s, a, K, tau_base;
  model::MatQP Y;
  model::MatXQ J;
  Scalar(double m0, double k, double v) {
    nom.M = model::MatQ::Constant(1, 1, m0);
    nom.C = model::MatQ::Zero(1, 1);
    nom.B = model::MatQ::Zero(1, 1);
    nom.Bqdot = VecQ::Zero(1);
    nom.Kq = VecQ::Zero(1);
    nom.G = VecQ::Zero(1);
    qdot = VecQ::Constant(1, v);
    s = qdot;
    a = VecQ::Zero(1);
    K = VecQ::Constant(1, k);
    tau_base = -k * s;
    Y = model::MatQP::Zero(1, 1);
    J = model::MatXQ::Zero(1, 1);
  }
  control::ImplicitStepInput input(double h) const {
    control::ImplicitStepInput in;
    in.h = h;
    in.nominal = &nom;
    in.qdot = &qdot;
    in.s = &s;
    in.a = &a;
    in.Y = &Y;
    in.J = &J;
    in.K = &K;
    in.tau_base = &tau_base;
    return in;
  }
};
}  // namespace

TEST(ImplicitStep, ScalarDampingIsBackwardEulerForEveryGain) {
  for (double x : {0.1, 1.0, 2.0, 10.0, 1e4}) {  // x = h K / m: explicit is unstable for x > 2
    const double m = 1e-4, h = 1e-3, k = x * m / h;
    Scalar sc(m, k, 1.0);
    control::ImplicitStep step;
    control::ImplicitStepOutput out;
    ASSERT_TRUE(step.solve(sc.input(h), out));
    EXPECT_NEAR(out.s_next[0], m / (m + h * k), 1e-12) << x;
    // The plant, integrated with the held torque, lands where the step predicted.
    const double v_next = 1.0 + h * out.tau[0] / m;
    EXPECT_NEAR(v_next, out.s_next[0], 1e-9) << x;
    EXPECT_LT(std::abs(v_next), 1.0) << x;
  }
}

TEST(ImplicitStep, NominalInertiaBelowTwiceTheTruthKeepsTheLoopContracting) {
  // DISCRETE_TIME 2: with the plant's m and the prediction's m0, the factor per step tends to
  // 1 - m0 / m for large gains: |.| < 1 iff m0 < 2 m.
  const double m = 1e-4, h = 1e-3, k = 1e3;
  for (double ratio : {0.1, 0.5, 1.0, 1.5, 1.9, 2.1, 3.0}) {
    Scalar sc(ratio * m, k, 1.0);
    control::ImplicitStep step;
    control::ImplicitStepOutput out;
    ASSERT_TRUE(step.solve(sc.input(h), out));
    const double factor = 1.0 + h * out.tau[0] / m;
    if (ratio < 2.0) {
      EXPECT_LT(std::abs(factor), 1.0) << ratio;
    } else {
      EXPECT_GT(std::abs(factor), 1.0) << ratio;
    }
  }
}

namespace {
teleop::testing::PlanarArm arm() {
  return teleop::testing::PlanarArm({0.5, 0.4, 0.3}, {1.0, 0.8, 0.6}, 0.4, 0.25, 9.81);
}

control::LawParams params(const model::Model& m, control::Discretization d) {
  control::LawParams p;
  p.discretization = d;
  p.lambda = 1.4;
  p.k_r = 1.0;
  p.k_J = 0.1;
  p.K = VecQ::Constant(m.dof(), 2.5);
  p.theta0 = m.params() * 1.2;
  p.robust.gamma = 1.0;
  p.robust.epsilon = 0.01;
  p.disturbance.enabled = true;
  p.disturbance.eta = 2.0;
  p.disturbance.varepsilon = 0.01;
  return p;
}

control::RemoteState remote() {
  control::RemoteState r;
  r.X = VecX::Zero(2);
  r.Xdot = VecX::Zero(2);
  r.X << 0.6, 0.7;
  r.Xdot << 0.1, -0.05;
  return r;
}
}  // namespace

TEST(ImplicitLaw, TendsToTheContinuousLawAsThePeriodShrinks) {
  // Away from the layers' switching, the implicit torque differs from the law at the sample by
  // O(h): the difference shrinks tenfold per decade of h.
  auto m = arm();
  VecQ q(3), qd(3);
  q << 0.6, 0.3, 0.2;
  qd << 0.2, -0.1, 0.3;
  double prev = 0.0;
  for (double h : {1e-3, 1e-4, 1e-5, 1e-6}) {
    control::TaskSpaceLaw law(m, params(m, control::Discretization::kImplicit));
    const auto& o = law.step(q, qd, remote(), h);
    const double d = (o.tau_law - o.tau_raw).norm();
    if (prev > 0.0) {
      EXPECT_LT(d, 0.2 * prev) << h;
      EXPECT_GT(d, 0.05 * prev) << h;  // first order, not better: it is backward Euler
    }
    prev = d;
  }
  EXPECT_LT(prev, 1e-3);
}

TEST(ImplicitLaw, ExplicitSwitchKeepsTheSampledLaw) {
  auto m = arm();
  VecQ q(3), qd(3);
  q << 0.6, 0.3, 0.2;
  qd << 0.2, -0.1, 0.3;
  control::TaskSpaceLaw law(m, params(m, control::Discretization::kExplicit));
  const auto& o = law.step(q, qd, remote(), 1e-3);
  EXPECT_EQ((o.tau_law - o.tau_raw).norm(), 0.0);
  EXPECT_EQ((o.s_next - o.s).norm(), 0.0);
  EXPECT_EQ(o.implicit_sweeps, 0);
}

TEST(ImplicitLaw, SetValuedLayersAreAcceptedOnlyWhenImplicit) {
  auto m = arm();
  auto p = params(m, control::Discretization::kImplicit);
  p.robust.epsilon = 0.0;
  p.disturbance.varepsilon = 0.0;
  EXPECT_NO_THROW(control::TaskSpaceLaw(m, p));
  p.discretization = control::Discretization::kExplicit;
  try {
    control::TaskSpaceLaw law(m, p);
    FAIL() << "explicit law with epsilon = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robust.epsilon"), std::string::npos) << e.what();
  }
}

TEST(ImplicitLaw, StepAllocatesNothingWithBothRobustTerms) {
  auto m = arm();
  auto p = params(m, control::Discretization::kImplicit);
  p.robust.epsilon = 0.0;
  control::TaskSpaceLaw law(m, p);
  VecQ q(3), qd(3);
  q << 0.6, 0.3, 0.2;
  qd << 0.2, -0.1, 0.3;
  (void)law.step(q, qd, remote(), 1e-3);
  teleop::testing::AllocationScope c;
  for (int k = 0; k < 50; ++k) {
    qd[0] = 0.2 + 0.01 * k;
    (void)law.step(q, qd, remote(), 1e-3);
  }
  EXPECT_EQ(c.count(), 0u);
}

namespace {
// Closed loop of one arm tracking a fixed remote at period h (plant integrated finely with the
// torque held), started off the surface; returns max |s| over the last half and whether finite.
struct LoopResult {
  double s_tail = 0.0, tau_tv = 0.0;
  bool finite = true;
  int robust_inside = 0, ticks = 0;
};
LoopResult hold_loop(control::Discretization d, double eps, double h, double t_end, double mass_scale) {
  // A light arm: inertias ~1e-4 kg m^2, where -K s with K = 2.5 at 1 kHz is sampled-unstable.
  teleop::testing::PlanarArm plant_arm({0.1, 0.08, 0.06}, {0.05 * mass_scale, 0.04 * mass_scale, 0.03 * mass_scale},
                                       0.4, 0.25, 9.81);
  auto p = params(plant_arm, d);
  p.robust.epsilon = eps;
  p.disturbance.varepsilon = std::max(eps, d == control::Discretization::kExplicit ? 0.01 : 0.0);
  p.theta0 = plant_arm.params() * 1.2;
  control::TaskSpaceLaw law(plant_arm, p);
  model::Data pd = plant_arm.make_data();
  VecQ q(3), qd = VecQ::Zero(3);
  q << 0.6, 0.3, 0.2;
  control::RemoteState r = remote();
  plant_arm.compute_kinematics(pd, q, qd);
  r.X = pd.h;
  r.X[0] += 0.02;
  r.Xdot.setZero();
  LoopResult res;
  const int n = static_cast<int>(t_end / h), sub = 20;
  VecQ tau_prev = VecQ::Zero(3);
  for (int k = 0; k < n; ++k) {
    const auto& o = law.step(q, qd, r, h);
    if (!o.tau.allFinite() || o.tau.norm() > 1e6) {
      res.finite = false;
      return res;
    }
    if (k > 0) res.tau_tv += (o.tau - tau_prev).cwiseAbs().sum();
    tau_prev = o.tau;
    if (std::getenv("TELEOP_TEST_TRACE") && k % 50 == 0)
      std::printf("%d t=%.3f |s|=%.3e |tau|=%.3e u=%.3e d=%.3e in=%d/%d sw=%d\n", static_cast<int>(d), k * h,
                  o.s.norm(), o.tau.norm(), o.u.norm(), o.delta.norm(), o.robust_layer.inside,
                  o.disturbance_layer.inside, o.implicit_sweeps);
    if (k > n / 2) {
      res.s_tail = std::max(res.s_tail, o.s.norm());
      res.robust_inside += o.robust_layer.inside ? 1 : 0;
      ++res.ticks;
    }
    for (int i = 0; i < sub; ++i) {
      plant_arm.compute_dynamics(pd, q, qd);
      const VecQ rhs = o.tau - pd.C * qd - pd.Bqdot - pd.Kq - pd.G;
      const VecQ qdd = pd.M.ldlt().solve(rhs);
      qd += (h / sub) * qdd;
      q += (h / sub) * qd;
    }
  }
  return res;
}
}  // namespace

TEST(ImplicitLaw, HoldsALightArmThatTheExplicitLawLosesAt1kHz) {
  const auto ex = hold_loop(control::Discretization::kExplicit, 0.01, 1e-3, 2.0, 1.0);
  const auto im = hold_loop(control::Discretization::kImplicit, 0.01, 1e-3, 2.0, 1.0);
  EXPECT_FALSE(ex.finite && ex.s_tail < 1.0) << "explicit s_tail " << ex.s_tail;
  ASSERT_TRUE(im.finite);
  EXPECT_LT(im.s_tail, 1e-2);
  // The same explicit law is fine when the period is short enough: the loss is the sampling.
  const auto ex_fast = hold_loop(control::Discretization::kExplicit, 0.01, 2e-5, 0.5, 1.0);
  EXPECT_TRUE(ex_fast.finite);
}

TEST(ImplicitLaw, SetValuedRobustTermsDoNotChatter) {
  // eps = 0: the implicit inclusion reaches the surface and stays (no sign switching), so the
  // torque settles; the explicit law with its 0.01 layer is run slowly enough to be stable.
  const auto im = hold_loop(control::Discretization::kImplicit, 0.0, 1e-3, 2.0, 10.0);
  ASSERT_TRUE(im.finite);
  EXPECT_LT(im.s_tail, 1e-3);
  EXPECT_GT(im.robust_inside, im.ticks * 9 / 10);  // on the surface (sigma+ = 0) most ticks
}
