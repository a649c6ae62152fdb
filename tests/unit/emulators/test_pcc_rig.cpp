// The emulated rig behind teleop_pneumatic_emulator --scenario: the valves' net torque is the
// first-order lag of the steady torque after the dead time (what the scenario's simulated
// actuator models), and the plant is the scenario's own PCC truth plant, step for step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "teleop/emulators/pcc_rig.hpp"
#include "teleop/emulators/pneumatic_valves.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace em = teleop::emulators;
namespace ts = teleop::sim;

namespace {

const std::string kRig = std::string(TELEOP_SCENARIO_DIR) + "/planar_rtsbt_rig.yaml";

std::vector<std::uint16_t> duties(int segments, int channel, double u) {
  std::vector<std::uint16_t> d(static_cast<std::size_t>(2 * segments), 0);
  d[static_cast<std::size_t>(channel)] = static_cast<std::uint16_t>(std::lround(u * 10000));
  return d;
}

}  // namespace

TEST(PneumaticValves, NetTorqueIsTheSteadyTorqueLaggedAfterTheDeadTime) {
  em::PneumaticValvesConfig c;
  c.segments = 1;
  em::PneumaticValves v(c);
  const double h = 1e-3;
  const auto a = duties(1, 0, 0.6), b = duties(1, 1, 0.4);
  const int dead = static_cast<int>(std::lround(c.dead_time_s / h));
  // A on for 0.5 s, then B on: A exhausts while B fills, both with the same lag, so A minus B
  // is one first-order lag of the signed steady torque (superposition).
  double expect = 0, worst = 0;
  for (int k = 0; k < 1000; ++k) {
    v.substep(h, k < 500 ? a : b);
    const int applied = k - dead;  // the duty that reaches the compartments now
    const double target = applied < 0 ? 0.0 : v.steady_torque(applied < 500 ? 0.6 : -0.4);
    expect += (target - expect) * (1.0 - std::exp(-h / c.pressure_tau_s));
    worst = std::max(worst, std::abs(v.torque_nm()[0] - expect));
    if (k < dead) {
      EXPECT_EQ(v.torque_nm()[0], 0.0) << "torque before the dead time, tick " << k;
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(v.torque_nm()[0], 0.9 * v.steady_torque(-0.4)) << "B did not take over";
}

TEST(PneumaticValves, TorquePlayHoldsUntilThePneumaticTorqueLeavesTheBand) {
  em::PneumaticValvesConfig c;
  c.segments = 1;
  c.dead_time_s = 0;
  c.torque_play_nm = 0.05;
  em::PneumaticValves v(c);
  const auto a = duties(1, 0, 0.3);
  for (int k = 0; k < 2000; ++k) v.substep(1e-3, a);
  const double up = v.torque_nm()[0];
  EXPECT_NEAR(up, v.steady_torque(0.3) - 0.05, 1e-6);  // lags the rising torque by the half-width
  const auto less = duties(1, 0, 0.29);                // a step down smaller than the band: the torque stays
  for (int k = 0; k < 2000; ++k) v.substep(1e-3, less);
  EXPECT_DOUBLE_EQ(v.torque_nm()[0], up);
}

TEST(PccRig, SettlesAtTorqueOverStiffnessOnTheDrivenSegmentOnly) {
  const auto sc = ts::load_scenario(kRig);
  em::PneumaticValvesConfig c;  // no play: the equilibrium is exactly K q = tau (horizontal plane)
  em::PccRig rig(sc, c);
  ASSERT_EQ(rig.dof(), 3u);
  EXPECT_DOUBLE_EQ(rig.segment_length_m(), 0.125);
  const double k = 0.75;             // the scenario's true k (follower.model.params[3])
  const auto d = duties(3, 3, 0.5);  // segment 2, compartment B
  for (int t = 0; t < 3000; ++t) rig.step(d);
  EXPECT_NEAR(rig.curvature()[1], rig.valves().steady_torque(-0.5) / k, 1e-4);
  EXPECT_NEAR(rig.curvature()[0], 0.0, 1e-4);
  EXPECT_NEAR(rig.curvature()[2], 0.0, 1e-4);
}

TEST(PccRig, IsTheScenariosPlantUnderTheValveTorque) {
  // The same truth model, q0 and integrator as the node's --plant sim, driven by the valves'
  // torque: the rig's trajectory is that plant's, bit for bit.
  const auto sc = ts::load_scenario(kRig, {"follower.q0=[0.2, -0.1, 0.3]"});
  em::PneumaticValvesConfig c;
  em::PccRig rig(sc, c);
  em::PneumaticValves valves(c);
  ts::Plant plant(ts::make_model(sc.follower.model, "test"), rig.plant().q(), rig.plant().qdot(), sc.integrator);
  teleop::model::VecQ tau = teleop::model::VecQ::Zero(3);
  double moved = 0;
  for (int t = 0; t < 1500; ++t) {
    const auto d = duties(3, t < 700 ? 0 : 5, t < 700 ? 0.7 : 0.4);
    rig.step(d);
    valves.substep(1e-3, d);
    for (int i = 0; i < 3; ++i) tau[i] = valves.torque_nm()[static_cast<std::size_t>(i)];
    plant.step(t * 1e-3, 1e-3, tau, nullptr);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(rig.curvature()[static_cast<std::size_t>(i)], plant.q()[i]) << "tick " << t;
    moved = std::max(moved, std::abs(plant.q()[0] - 0.2));
  }
  EXPECT_GT(moved, 0.5) << "the valves did not move the arm; the comparison would be vacuous";
}

TEST(PccRig, StepAllocatesNothing) {
  const auto sc = ts::load_scenario(kRig);
  em::PccRig rig(sc, em::PneumaticValvesConfig{});
  const auto d = duties(3, 2, 0.5);
  rig.step(d);
  teleop::testing::AllocationScope scope;
  for (int t = 0; t < 500; ++t) rig.step(d);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(std::abs(rig.curvature()[1]), 0.1);
}

TEST(PccRig, RejectsAFollowerThatIsNotAPlanarPccArmNamingTheFile) {
  const auto sc = ts::load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/spatial_rtsbt.yaml");
  try {
    em::PccRig rig(sc, em::PneumaticValvesConfig{});
    FAIL() << "accepted a spatial follower";
  } catch (const ts::ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("spatial_rtsbt.yaml: follower"), std::string::npos) << what;
    EXPECT_NE(what.find("planar"), std::string::npos) << what;
  }
}
