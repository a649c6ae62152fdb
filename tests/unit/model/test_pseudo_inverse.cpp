#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#include "teleop/model/pseudo_inverse.hpp"

using namespace teleop::model;

namespace {
MatQX pinv_at(const MatXQ& j, const MatXQ& jdot, const PinvOptions& opt) {
  MatQX p, pd;
  (void)damped_pinv(j, jdot, opt, p, pd);
  return p;
}
}  // namespace

TEST(PseudoInverse, ExactAwayFromSingularity) {
  MatXQ j(3, 4), jd(3, 4);
  j << 1, 0.2, 0.1, 0.3, 0.0, 1.1, 0.4, 0.2, 0.3, 0.1, 0.9, 0.5;
  jd.setZero();
  MatQX p, pd;
  const auto r = damped_pinv(j, jd, PinvOptions{}, p, pd);
  EXPECT_FALSE(r.damped);
  EXPECT_LT((j * p - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(PseudoInverse, DerivativeMatchesFiniteDifferenceWhileDamped) {
  MatXQ j(3, 4), jd(3, 4);
  j << 1, 0.2, 0.1, 0.3, 0.0, 1.1, 0.4, 0.2, 0.3, 0.1, 0.9, 0.5;
  jd << 0.3, -0.1, 0.2, 0.0, 0.5, 0.1, -0.2, 0.3, 0.0, 0.2, 0.1, -0.4;
  PinvOptions opt;
  opt.det_threshold = 10.0;  // force the damped branch
  opt.mu_max = 0.5;
  MatQX p, pd;
  const auto r = damped_pinv(j, jd, opt, p, pd);
  ASSERT_TRUE(r.damped);
  const double h = 1e-6;
  const MatQX fd = (pinv_at(j + h * jd, jd, opt) - pinv_at(j - h * jd, jd, opt)) / (2 * h);
  EXPECT_LT((fd - pd).norm(), 1e-6 * (1.0 + pd.norm()));
}

TEST(PseudoInverse, BoundedAtExactSingularity) {
  MatXQ j(2, 2), jd(2, 2);
  j << 1, 1, 2, 2;  // rank 1
  jd << 0.1, 0.0, 0.0, 0.1;
  MatQX p, pd;
  const auto r = damped_pinv(j, jd, PinvOptions{}, p, pd);
  EXPECT_TRUE(r.damped);
  EXPECT_TRUE(p.allFinite());
  EXPECT_TRUE(pd.allFinite());
  EXPECT_LT(p.norm(), 1.0 / PinvOptions{}.mu_max);
}

// The planar (2-row) Jacobians take a fixed-size path: same definition, J^+ = J^T (J J^T + mu^2 I)^-1.
TEST(PseudoInverse, PlanarPathMatchesTheDefinitionDampedAndUndamped) {
  MatXQ j(2, 3), jd(2, 3);
  j << 0.3, -0.1, 0.25, 0.05, 0.2, 0.12;
  jd << 0.3, -0.1, 0.2, 0.5, 0.1, -0.2;
  for (const double threshold : {1e-4, 10.0}) {
    PinvOptions opt;
    opt.det_threshold = threshold;
    opt.mu_max = 0.5;
    MatQX p, pd;
    const auto r = damped_pinv(j, jd, opt, p, pd);
    EXPECT_EQ(r.damped, threshold > 1.0);
    const Eigen::MatrixXd jj = j, gram = jj * jj.transpose();
    EXPECT_NEAR(r.det, gram.determinant(), 1e-15);
    const Eigen::MatrixXd ref = jj.transpose() * (gram + r.mu2 * Eigen::MatrixXd::Identity(2, 2)).inverse();
    EXPECT_LT((Eigen::MatrixXd(p) - ref).norm(), 1e-12 * ref.norm());
    const double h = 1e-6;
    const MatQX fd = (pinv_at(j + h * jd, jd, opt) - pinv_at(j - h * jd, jd, opt)) / (2 * h);
    EXPECT_LT((fd - pd).norm(), 1e-6 * (1.0 + pd.norm()));
  }
}

#include "teleop/testing/alloc_counter.hpp"

TEST(PseudoInverse, AllocatesNothing) {
  MatXQ j(3, 4), jd(3, 4);
  j.setRandom();
  jd.setRandom();
  MatQX p, pd;
  PinvOptions opt;
  opt.det_threshold = 10.0;
  teleop::testing::AllocationScope scope;
  MatXQ j2 = j.topRows(2), jd2 = jd.topRows(2);
  for (int i = 0; i < 100; ++i) (void)damped_pinv(j, jd, opt, p, pd);
  for (int i = 0; i < 100; ++i) (void)damped_pinv(j2, jd2, opt, p, pd);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(AllocationCounter, SeesAHeapAllocation) {
  teleop::testing::AllocationScope scope;
  std::vector<int> v(100);
  v[7] = 1;
  EXPECT_GE(scope.count(), 1u);
  EXPECT_EQ(v[7], 1);
}
