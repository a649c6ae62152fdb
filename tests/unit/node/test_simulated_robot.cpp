// The node's simulated robot (--plant sim) and teleop_sim's arm are one construction
// (sim::SimulatedArm): the truth is the scenario's plant_model when it has one, and a sensor
// fault moves what the law sees, not what the record shows. Before, the node built its truth
// from `model` alone and ignored both.
#include <gtest/gtest.h>

#include <cmath>

#include "teleop/node/robot_port.hpp"
#include "teleop/sim/environment.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/simulated_arm.hpp"

namespace tn = teleop::node;
namespace ts = teleop::sim;
using teleop::model::VecQ;

namespace {

ts::Scenario scenario(std::vector<std::string> sets) {
  return ts::load_scenario(TELEOP_SOURCE_DIR "/sim/scenarios/planar_rtsbt_exp.yaml", sets);
}

// Drives the node's follower port and an arm built as teleop_sim builds it with the same torques.
struct Pair {
  ts::Scenario sc;
  tn::SideSetup node;
  ts::SimulatedArm sim;
  ts::FollowerTipForce tip;
  double dt;
  int sub;
  explicit Pair(const ts::Scenario& s)
      : sc(s),
        node(tn::make_simulated_follower(sc)),
        sim(ts::build_arm(sc.follower, "follower", sc, 1.0 / sc.control_rate_hz)),
        tip(sc.walls, sc.follower.disturbance),
        dt(1.0 / sc.control_rate_hz),
        sub(std::max(1, static_cast<int>(std::lround(sc.plant_rate_hz / sc.control_rate_hz)))) {}
  int k0 = 0;  // ticks run so far: a second run() goes on in time
  void run(int ticks) {
    const VecQ tau = VecQ::Constant(node.robot->dof(), 0.05);
    for (int k = k0; k < k0 + ticks; ++k) {
      const double t = k * dt;
      node.robot->measure(t);
      node.robot->command(tau);
      node.robot->advance(t, dt);
      sim.measure(t);
      sim.actuator->command(tau);
      sim.advance(t, dt, sub, &tip);
    }
    k0 += ticks;
    node.robot->measure(k0 * dt);
    sim.measure(k0 * dt);
  }
};

}  // namespace

TEST(NodeSimulatedRobot, TruthIsTheScenariosPlantModelBitwiseAsTeleopSimsArm) {
  // The truth twice as heavy as the law's model says.
  Pair p(
      scenario({"follower.plant_model={preset: planar3_exp, params: [0.16, 0.16, 0.16, 0.75, 0.2], "
                "options: {quadrature_order: 6}}"}));
  ts::Scenario plain = p.sc;
  plain.follower.plant_model.reset();
  Pair without(plain);
  p.run(500);
  without.run(500);
  for (Eigen::Index i = 0; i < p.sim.plant->X().size(); ++i) {
    EXPECT_EQ(p.node.robot->true_X()[i], p.sim.plant->X()[i]) << i;  // bitwise: one implementation
    EXPECT_EQ(p.node.robot->X()[i], p.sim.plant->X()[i]) << i;       // no sensor fault: what is sent
  }
  for (Eigen::Index i = 0; i < p.sim.q.size(); ++i) EXPECT_EQ(p.node.robot->q()[i], p.sim.q[i]) << i;
  // And the plant_model matters: the model-only truth the node used to build moves elsewhere.
  EXPECT_GT((p.node.robot->true_X() - without.node.robot->true_X()).norm(), 1e-4);
}

// Checked against the plant and the model directly (not against a second SimulatedArm, which
// would be the same code): before the onset the port reports the plant's q; after it, q is the
// plant's plus the bias, the tip sent is the model's h at that biased q, the truth is the plant's.
TEST(NodeSimulatedRobot, SensorFaultBiasesWhatTheLawSeesAndLeavesTheRecordedTruth) {
  const std::vector<double> bias{0.3, -0.2, 0.1};
  Pair p(scenario({"follower.sensor_fault={bias: [0.3, -0.2, 0.1], bias_at_s: 0.1}"}));
  const tn::RobotPort& r = *p.node.robot;
  const auto model = ts::make_model(p.sc.follower.model, "follower.model");
  teleop::model::Data d = model->make_data();
  p.run(50);  // before the onset
  ASSERT_EQ(r.q().size(), static_cast<Eigen::Index>(bias.size()));
  for (Eigen::Index i = 0; i < r.q().size(); ++i) EXPECT_EQ(r.q()[i], p.sim.plant->q()[i]) << i;
  for (Eigen::Index i = 0; i < r.X().size(); ++i) EXPECT_EQ(r.X()[i], r.true_X()[i]) << i;
  p.run(250);  // past it (t = 0.3 s)
  const teleop::model::VecQ& q_true = p.sim.plant->q();
  for (Eigen::Index i = 0; i < r.q().size(); ++i)
    EXPECT_NEAR(r.q()[i] - q_true[i], bias[static_cast<std::size_t>(i)], 1e-12) << i;
  model->compute_kinematics(d, r.q(), r.qdot());
  for (Eigen::Index i = 0; i < r.X().size(); ++i) EXPECT_EQ(r.X()[i], d.h[i]) << i;  // the sensed tip goes out
  for (Eigen::Index i = 0; i < r.X().size(); ++i) EXPECT_EQ(r.true_X()[i], p.sim.plant->X()[i]) << i;
  EXPECT_GT((r.X() - r.true_X()).norm(), 0.01);
}
