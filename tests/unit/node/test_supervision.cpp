// NodeSupervision: the node-side monitor + supervisor on the 4.5 scenario's sides, without
// DDS: two instances exchange their storage terms through an in-test constant delay.
#include <gtest/gtest.h>

#include <deque>

#include "teleop/node/robot_port.hpp"
#include "teleop/node/supervision.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace {

using namespace teleop;
using model::VecQ;
using model::VecX;

const std::string kScenario = std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/spatial_rtsbt.yaml";

struct Packet {
  double stamp = 0.0;
  VecX X, Xdot;
  std::array<double, transport::kStorageTermsMax> storage{};
  double e_in = 0.0;
};

// One node's side driven by its simulated robot, with its supervision.
struct NodeSide {
  sim::Scenario sc;
  node::SideSetup setup;
  std::unique_ptr<node::NodeSupervision> sup;
  control::StateMsg ref;
  VecQ tau;
  bool leader;
  NodeSide(bool is_leader, bool apply, std::vector<std::string> sets = {}) : leader(is_leader) {
    sc = sim::load_scenario(kScenario, sets);
    setup = leader ? node::make_simulated_leader(sc) : node::make_simulated_follower(sc);
    node::SupervisionOptions o;
    o.apply = apply;
    sup = std::make_unique<node::NodeSupervision>(sc, leader, *setup.controller_model, 1e-3, o);
    ref.X = VecX::Zero(setup.robot->task_dim());
    ref.Xdot = VecX::Zero(setup.robot->task_dim());
  }
  // The first tick from q0 with a given joint velocity, uncoupled peer: the law's and the applied torque.
  std::pair<VecQ, VecQ> first_tick(const VecQ& qdot) {
    auto& r = *setup.robot;
    r.measure(0.0);
    const auto& lo = setup.side->step(0.0, r.q(), qdot, ref, 1e-3);
    VecQ applied = lo.tau;
    const VecX fin = leader ? r.force() : VecX(-r.force());
    (void)sup->after_law(0.0, lo, r.q(), qdot, 0.0, fin, node::PeerStatus{false, false}, applied);
    return {lo.tau, applied};
  }
  // One tick: law, supervision, command; returns the terms it would send.
  Packet tick(double t, bool peer_alive) {
    auto& r = *setup.robot;
    r.measure(t);
    if (sup->applying()) setup.side->law().set_lambda(sup->lambda(), sup->lambda_dot());
    const auto& lo = setup.side->step(t, r.q(), r.qdot(), ref, 1e-3);
    tau = lo.tau;
    const VecX fin = leader ? r.force() : VecX(-r.force());
    Packet p;
    const auto& terms =
        sup->after_law(t, lo, r.q(), r.qdot(), 0.0, fin, node::PeerStatus{peer_alive, true, &ref.X}, tau);
    std::copy(terms.begin(), terms.end(), p.storage.begin());
    p.stamp = t;
    p.e_in = sup->energy_in();
    p.X = r.X();
    p.Xdot = r.Xdot();
    r.command(tau);
    r.advance(t, 1e-3);
    return p;
  }
};

// Leader and follower over constant delays (in ticks); the peer state is the delayed X.
struct Pair {
  NodeSide l, f;
  std::deque<Packet> l2f, f2l;
  int d_r = 300, d_s = 400;
  double t = 0.0;
  // Before the first sample arrives each side sees the other's initial state (as teleop_sim).
  Pair(bool apply = true, std::vector<std::string> sets = {}) : l(true, apply, sets), f(false, apply, sets) {
    l.setup.robot->measure(0.0);
    f.setup.robot->measure(0.0);
    l.ref.X = f.setup.robot->X();
    f.ref.X = l.setup.robot->X();
  }
  void step(bool link_up = true, double extra_delay_r = 0.0) {
    const Packet pl = l.tick(t, link_up || t < 0.01);
    const Packet pf = f.tick(t, link_up || t < 0.01);
    if (link_up) {
      l2f.push_back(pl);
      f2l.push_back(pf);
    }
    while (l2f.size() > static_cast<std::size_t>(d_r)) {
      const Packet& p = l2f.front();
      f.ref.X = p.X;
      f.ref.Xdot = p.Xdot;
      f.sup->on_peer_energy(p.e_in);
      f.sup->on_peer_delay(0.3 + extra_delay_r);
      (void)f.sup->on_peer_state(p.stamp, p.X, p.storage, node::NodeSupervision::kTerms);
      l2f.pop_front();
    }
    while (f2l.size() > static_cast<std::size_t>(d_s)) {
      const Packet& p = f2l.front();
      l.ref.X = p.X;
      l.ref.Xdot = p.Xdot;
      l.sup->on_peer_energy(p.e_in);
      l.sup->on_peer_delay(0.4);
      (void)l.sup->on_peer_state(p.stamp, p.X, p.storage, node::NodeSupervision::kTerms);
      f2l.pop_front();
    }
    t += 1e-3;
  }
};

TEST(NodeSupervision, GoesFromSyncToRunAndAssemblesStorageFromThePeersTerms) {
  Pair p;
  EXPECT_EQ(p.f.sup->mode(), monitor::Mode::kSync);
  EXPECT_TRUE(p.f.sup->coupling_allowed());  // session-start sync: the peer's state is used as in teleop_sim
  for (int k = 0; k < 1500; ++k) p.step();
  EXPECT_EQ(p.f.sup->mode(), monitor::Mode::kRun);
  EXPECT_EQ(p.l.sup->mode(), monitor::Mode::kRun);
  const auto s = p.f.sup->summary("follower");
  EXPECT_GT(s["assembled"].get<int>(), 500);
  EXPECT_GT(p.f.sup->record().v1, 0.0);
  EXPECT_EQ(s["model"], "nominal");
  EXPECT_EQ(s["late_samples"].get<int>(), 0);
  EXPECT_EQ(s["mode_changes"][0]["to"], "run");
  EXPECT_EQ(s["mode_changes"][0]["cause"], "peer_ready");
}

TEST(NodeSupervision, PeerLostHoldsAndWithholdsCouplingFromTheGate) {
  Pair p;
  for (int k = 0; k < 3000; ++k) p.step();
  ASSERT_EQ(p.f.sup->mode(), monitor::Mode::kRun) << p.f.sup->summary("follower").dump(1);
  for (int k = 0; k < 300; ++k) p.step(false);
  EXPECT_EQ(p.f.sup->mode(), monitor::Mode::kHold);
  EXPECT_FALSE(p.f.sup->coupling_allowed());  // the gate must keep the reference held
  EXPECT_EQ(p.f.sup->outputs().ramp, 0.0);
  const auto s = p.f.sup->summary("follower");
  bool lost = false;
  for (const auto& e : s["mode_changes"]) lost = lost || (e["to"] == "hold" && e["cause"] == "peer_lost");
  EXPECT_TRUE(lost) << s.dump(1);
}

TEST(NodeSupervision, RegulatedFollowerHoldLeavesTheLawsTorque) {
  NodeSide f(false, true);  // the gate's frozen reference holds the follower: the torque is the law's
  const auto [law, tau] = f.first_tick(VecQ::Zero(f.setup.robot->dof()));
  EXPECT_EQ(tau, law);
}

TEST(NodeSupervision, LeaderKeepsItsLawTorqueAndIsDampedBeforeRun) {
  NodeSide l(true, true);
  // A moving leader: the damping -J^T (d Xdot) is added to the law's torque.
  const VecQ qdot = VecQ::Constant(l.setup.robot->dof(), 0.2);
  const auto [law, tau] = l.first_tick(qdot);
  auto& m = *l.setup.controller_model;
  model::Data d = m.make_data();
  m.compute_kinematics(d, l.setup.robot->q(), qdot);
  const VecX xdot = d.J * qdot;
  ASSERT_GT(xdot.norm(), 0.05);
  const VecQ expect = law - d.J.transpose() * (20.0 * xdot);
  EXPECT_TRUE(tau.isApprox(expect, 1e-9)) << tau.transpose() << " vs " << expect.transpose();
}

TEST(NodeSupervision, ObserveOnlyLeavesTheTorqueAndLambdaAlone) {
  NodeSide f(false, false);
  const auto [law, tau] = f.first_tick(VecQ::Zero(f.setup.robot->dof()));
  EXPECT_EQ(tau, law);
  EXPECT_EQ(f.sup->lambda(), 1.4);
  EXPECT_TRUE(f.sup->coupling_allowed());
}

TEST(NodeSupervision, DelaysBeyondTbarLeaveRunOnTheLateRate) {
  Pair p;
  for (int k = 0; k < 2000; ++k) p.step();
  ASSERT_EQ(p.f.sup->mode(), monitor::Mode::kRun) << p.f.sup->summary("follower").dump(1);
  // Every leader sample now arrives 50 ms beyond Tbar_r (the in-test line keeps delivering).
  double left_at = -1.0;
  for (int k = 0; k < 200 && left_at < 0; ++k) {
    p.step(true, 0.05);
    if (p.f.sup->mode() != monitor::Mode::kRun) left_at = p.t;
  }
  ASSERT_GT(left_at, 0.0);
  // 5 % of the 1000-sample late window: the 50th late sample.
  EXPECT_NEAR(left_at - 2.0, 0.05, 0.003);
  const auto s = p.f.sup->summary("follower");
  EXPECT_EQ(s["mode_changes"].back()["cause"], "late_rate");
  EXPECT_GT(s["late_samples"].get<int>(), 0);
  EXPECT_GT(s["precondition_violations"].get<int>(), 0);
}

// One direction's delay grows (leader -> follower 0.3 -> 0.4 s): only the follower measures it.
// With the MonitorReports exchanged (10 Hz, as the nodes do) the leader schedules on the same
// Tbar and the same supervisor factors, so the two lambdas agree; without them the leader keeps
// its nominal lambda while the follower's drops, and the theorem's common lambda is lost.
TEST(NodeSupervision, LambdasOfBothNodesAgreeThroughTheReportsWhenOneDirectionSlows) {
  auto run = [](bool reports) {
    Pair p;
    transport::MonitorReport rl{}, rf{};
    for (int k = 0; k < 5000; ++k) {
      p.step(true, k >= 2000 ? 0.1 : 0.0);
      if (reports && k % 100 == 0) {
        p.l.sup->fill_report(rl);
        p.f.sup->fill_report(rf);
        p.f.sup->on_peer_report(rl);
        p.l.sup->on_peer_report(rf);
      }
    }
    return std::pair{p.l.sup->lambda(), p.f.sup->lambda()};
  };
  const auto [l_on, f_on] = run(true);
  const auto [l_off, f_off] = run(false);
  std::printf("lambda with reports: leader %.4f follower %.4f; without: leader %.4f follower %.4f\n", l_on, f_on, l_off,
              f_off);
  EXPECT_LT(f_on, 0.95 / 0.8 + 1e-9);  // at most (1 - margin) / (0.4 + 0.4)
  EXPECT_NEAR(l_on, f_on, 0.01) << "leader " << l_on << " follower " << f_on;
  EXPECT_GT(l_off - f_off, 0.1) << "leader " << l_off << " follower " << f_off;  // what the reports fix
}

TEST(NodeSupervision, DelayWithinTheUncertaintyIsNotLate) {
  Pair p;
  for (int k = 0; k < 1500; ++k) p.step(true, 0.001);  // 1 ms over Tbar_r: transport hop, default uncertainty 2 ms
  const auto s = p.f.sup->summary("follower");
  EXPECT_EQ(s["late_samples"].get<int>(), 0);
  EXPECT_EQ(s["precondition_violations"].get<int>(), 0);
}

TEST(NodeSupervision, ReportCarriesModeAndStorage) {
  Pair p;
  for (int k = 0; k < 1500; ++k) p.step();
  transport::MonitorReport r{};
  p.f.sup->fill_report(r);
  EXPECT_EQ(r.mode, static_cast<std::uint8_t>(monitor::Mode::kRun));
  EXPECT_EQ(r.storage_count, transport::kStorageTermsMax);
  EXPECT_GT(r.storage[0], 0.0);  // V_1
  EXPECT_EQ(r.transition_count, 1u);
  // The peer's report sets the other mode column of the log.
  p.l.sup->on_peer_report(r);
  (void)p.l.tick(p.t, true);
  EXPECT_EQ(p.l.sup->record().mode_s, static_cast<int>(monitor::Mode::kRun));
}

// The passivity observer/controller on each node's channel port, with E_in carried by the
// peer's states: observing only, it sees the energy deficit of the delayed channel (W < 0) and
// changes nothing; enabled, it damps exactly that deficit and E_out stays within what the peer
// put in (W >= 0 up to the last step's rounding).
TEST(NodeSupervision, PassivityControllerDampsTheChannelsDeficitOnlyWhenEnabled) {
  Pair off;
  Pair on(true, {"monitor.passivity.enabled=true"});
  for (int k = 0; k < 3000; ++k) {
    off.step();
    on.step();
  }
  for (auto* side : {&off.f, &off.l}) {
    const auto j = side->sup->summary("x")["passivity"];
    EXPECT_FALSE(j["control"].get<bool>());
    EXPECT_EQ(j["active_steps"].get<int>(), 0);
    EXPECT_LT(j["min_observed_w"].get<double>(), 0.0) << j.dump();    // the delayed channel generates energy
    EXPECT_GT(j["peer_energy_in_J"].get<double>(), 0.0) << j.dump();  // the peer's E_in arrived
  }
  for (auto* side : {&on.f, &on.l}) {
    const auto j = side->sup->summary("x")["passivity"];
    EXPECT_TRUE(j["control"].get<bool>());
    EXPECT_GT(j["active_steps"].get<int>(), 0);
    EXPECT_GT(j["dissipated_J"].get<double>(), 0.0);
    EXPECT_LE(j["energy_out_J"].get<double>(), j["peer_energy_in_J"].get<double>() + 1e-6) << j.dump();
  }
}

TEST(NodeSupervision, TickAllocatesNothing) {
  Pair p;
  for (int k = 0; k < 1200; ++k) p.step();  // warm: histories filled, run reached
  // One supervised tick of each side plus a peer sample, with preallocated inputs.
  auto& f = p.f;
  auto& r = *f.setup.robot;
  const Packet pk = p.l2f.front();
  VecQ tau = VecQ::Zero(r.dof());
  VecX fin = VecX::Zero(r.task_dim());
  transport::MonitorReport rep{};
  std::uint64_t n = 0;
  for (int k = 0; k < 50; ++k) {
    const double t = p.t + k * 1e-3;
    r.measure(t);
    f.setup.side->law().set_lambda(f.sup->lambda(), f.sup->lambda_dot());
    const auto& lo = f.setup.side->step(t, r.q(), r.qdot(), f.ref, 1e-3);
    fin = -r.force();
    teleop::testing::AllocationScope scope;
    f.sup->on_peer_delay(0.3);
    (void)f.sup->on_peer_state(pk.stamp, pk.X, pk.storage, node::NodeSupervision::kTerms);
    tau = lo.tau;
    (void)f.sup->after_law(t, lo, r.q(), r.qdot(), 0.0, fin, node::PeerStatus{true, true, &f.ref.X}, tau);
    f.sup->fill_report(rep);
    f.sup->on_peer_report(rep);
    (void)f.sup->coupling_allowed();
    n += scope.count();
  }
  EXPECT_EQ(n, 0u);
}

}  // namespace
