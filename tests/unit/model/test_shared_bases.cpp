// share_bases: models of one geometry that reuse each other's unit-parameter terms must give
// bitwise the results of a fresh evaluation, whichever model evaluated the state first.
#include <gtest/gtest.h>

#include <random>

#include "model_test_util.hpp"
#include "teleop/model/basis_model.hpp"
#include "teleop/model/presets.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace teleop::model {
namespace {

std::unique_ptr<BasisModel> as_basis(std::unique_ptr<Model> m) {
  auto* b = dynamic_cast<BasisModel*>(m.get());
  if (b == nullptr) return nullptr;
  (void)m.release();
  return std::unique_ptr<BasisModel>(b);
}

void expect_bitwise_equal(const Data& a, const Data& b) {
  EXPECT_TRUE(a.h == b.h);
  EXPECT_TRUE(a.J == b.J);
  EXPECT_TRUE(a.Jdot == b.Jdot);
  EXPECT_TRUE(a.M == b.M);
  EXPECT_TRUE(a.C == b.C);
  EXPECT_TRUE(a.G == b.G);
  EXPECT_TRUE(a.Kq == b.Kq);
  EXPECT_TRUE(a.B == b.B);
  EXPECT_TRUE(a.Bqdot == b.Bqdot);
  EXPECT_TRUE(a.Y == b.Y);
}

class SharedBases : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedBases, SharedEvaluationIsBitwiseAFreshOne) {
  const auto truth = as_basis(make_preset(GetParam()));
  ASSERT_TRUE(truth);
  // The law's model: same geometry, other Theta (as the simulator's controller model).
  const VecP theta_other = 1.3 * truth->params();
  const auto other = as_basis(truth->with_params(theta_other));
  const auto fresh_truth = truth->with_params(truth->params());
  const auto fresh_other = truth->with_params(theta_other);
  ASSERT_TRUE(share_bases(*truth, *other));
  const int n = truth->dof();
  Data dt = truth->make_data(), d_o = other->make_data(), ft = fresh_truth->make_data(), fo = fresh_other->make_data();
  std::mt19937 rng(7);
  for (int k = 0; k < 4; ++k) {
    const VecQ q = test::random_q(GetParam(), n, rng), qd = test::random_v(n, rng);
    const VecQ v = test::random_v(n, rng), a = test::random_v(n, rng);
    // The simulator's order: kinematics first (which fills the shared terms), then the rest.
    truth->compute_kinematics(dt, q, qd);
    fresh_truth->compute_kinematics(ft, q, qd);
    EXPECT_TRUE(dt.h == ft.h && dt.J == ft.J && dt.Jdot == ft.Jdot);
    // Alternate which model fills the shared terms first; the second one reuses them.
    if (k % 2 == 0) {
      truth->compute_dynamics(dt, q, qd);
      other->compute_regressor(d_o, q, qd, v, a);
    } else {
      other->compute_regressor(d_o, q, qd, v, a);
      truth->compute_dynamics(dt, q, qd);
    }
    fresh_truth->compute_dynamics(ft, q, qd);
    fresh_other->compute_regressor(fo, q, qd, v, a);
    expect_bitwise_equal(dt, ft);
    expect_bitwise_equal(d_o, fo);
    // A changed velocity alone must not reuse the old terms (C depends on it).
    VecQ qd2 = qd;
    qd2[0] += 0.25;
    truth->compute_dynamics(dt, q, qd2);
    fresh_truth->compute_dynamics(ft, q, qd2);
    expect_bitwise_equal(dt, ft);
  }
}

// Shared models serve compute_kinematics from the full evaluation: that is only a pure
// speed-up if both give the same bits.
TEST_P(SharedBases, KinematicsCallIsBitwiseTheFullEvaluationsKinematics) {
  const auto m = make_preset(GetParam());
  Data dk = m->make_data(), dd = m->make_data();
  std::mt19937 rng(11);
  for (int k = 0; k < 4; ++k) {
    const VecQ q = test::random_q(GetParam(), m->dof(), rng), qd = test::random_v(m->dof(), rng);
    m->compute_kinematics(dk, q, qd);
    m->compute_dynamics(dd, q, qd);
    EXPECT_TRUE(dk.h == dd.h);
    EXPECT_TRUE(dk.J == dd.J);
    EXPECT_TRUE(dk.Jdot == dd.Jdot);
  }
}

TEST_P(SharedBases, SharedEvaluationAllocatesNothing) {
  const auto a = as_basis(make_preset(GetParam()));
  const auto b = as_basis(a->with_params(a->params()));
  ASSERT_TRUE(share_bases(*a, *b));
  Data da = a->make_data(), db = b->make_data();
  const int n = a->dof();
  const VecQ q = VecQ::Constant(n, 0.4), qd = VecQ::Constant(n, 0.1);
  teleop::testing::AllocationScope scope;
  a->compute_kinematics(da, q, qd);
  a->compute_dynamics(da, q, qd);
  b->compute_regressor(db, q, qd, qd, qd);
  a->compute_dynamics(da, q, qd);
  EXPECT_EQ(scope.count(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Presets, SharedBases, ::testing::ValuesIn(list_presets()),
                         [](const auto& param_info) { return param_info.param; });

TEST(SharedBasesGeometry, DifferentGeometriesAreNotShared) {
  const auto a = as_basis(make_preset("planar3_sim"));
  const auto b = as_basis(make_preset("planar3_exp"));
  const auto c = as_basis(make_preset("elbow2_sim"));
  EXPECT_FALSE(share_bases(*a, *b));  // same class, other lengths
  EXPECT_FALSE(share_bases(*a, *c));  // other class
  // Unshared, each still evaluates its own geometry.
  Data da = a->make_data(), db = b->make_data();
  const VecQ q = VecQ::Constant(3, 0.3), qd = VecQ::Constant(3, 0.2);
  a->compute_dynamics(da, q, qd);
  b->compute_dynamics(db, q, qd);
  EXPECT_FALSE(da.h == db.h);
}

}  // namespace
}  // namespace teleop::model
