#include <gtest/gtest.h>

#include "teleop/node/compat.hpp"
#include "teleop/sim/scenario.hpp"

namespace {
using namespace teleop;

sim::Scenario spatial() {
  return sim::load_scenario(std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/spatial_rtsbt.yaml");
}

TEST(Announce, CarriesGainsDelayBoundsAndTheRobotPairFromTheScenario) {
  const auto sc = spatial();
  const auto a = node::make_announce(sc, transport::Role::leader, 7, 3);
  EXPECT_EQ(a.role, transport::Role::leader);
  EXPECT_EQ(a.session_id, 7u);
  EXPECT_EQ(a.dim, 3);
  EXPECT_DOUBLE_EQ(a.lambda, 1.4);
  EXPECT_DOUBLE_EQ(a.k_r, 1.0);
  EXPECT_DOUBLE_EQ(a.k_J, 0.1);
  EXPECT_DOUBLE_EQ(a.Tbar_r, 0.3);
  EXPECT_DOUBLE_EQ(a.Tbar_s, 0.4);
  EXPECT_DOUBLE_EQ(a.control_rate_hz, 1000.0);
  EXPECT_STREQ(a.model_name.data(), "elbow3_sim/spatial2_sim_cv");
}

struct Pair {
  transport::SessionAnnounce l, f;
};
Pair pair() {
  const auto sc = spatial();
  return {node::make_announce(sc, transport::Role::leader, 0, 3),
          node::make_announce(sc, transport::Role::follower, 0, 3)};
}

TEST(Compatibility, SameScenarioOnBothSidesIsCompatible) {
  auto p = pair();
  EXPECT_FALSE(node::check_compatible(p.l, p.f));
  EXPECT_FALSE(node::check_compatible(p.f, p.l));
}

TEST(Compatibility, EachMismatchIsNamed) {
  struct Case {
    const char* field;
    void (*mutate)(transport::SessionAnnounce&);
  } cases[] = {
      {"protocol_version", [](transport::SessionAnnounce& a) { a.protocol_version = transport::kProtocolVersion + 1; }},
      {"dim", [](transport::SessionAnnounce& a) { a.dim = 2; }},
      {"control_rate_hz", [](transport::SessionAnnounce& a) { a.control_rate_hz = 500; }},
      {"lambda", [](transport::SessionAnnounce& a) { a.lambda = 1.2; }},
      {"k_r", [](transport::SessionAnnounce& a) { a.k_r = 2; }},
      {"k_J", [](transport::SessionAnnounce& a) { a.k_J = 0.2; }},
      {"Tbar_r", [](transport::SessionAnnounce& a) { a.Tbar_r = 0.5; }},
      {"Tbar_s", [](transport::SessionAnnounce& a) { a.Tbar_s = 0.5; }},
      {"model", [](transport::SessionAnnounce& a) { transport::set_model_name(a, "elbow2/planar3"); }},
      {"session_id", [](transport::SessionAnnounce& a) { a.session_id = 9; }},
      {"role", [](transport::SessionAnnounce& a) { a.role = transport::Role::leader; }},
  };
  for (const auto& c : cases) {
    auto p = pair();
    p.l.session_id = 5;
    if (std::string(c.field) != "session_id") p.f.session_id = 5;
    c.mutate(p.f);
    const auto mm = node::check_compatible(p.l, p.f);
    ASSERT_TRUE(mm) << c.field;
    EXPECT_EQ(mm->field, c.field);
    EXPECT_NE(mm->message().find(c.field), std::string::npos);
  }
}

TEST(Compatibility, SessionIdZeroAcceptsAny) {
  auto p = pair();
  p.f.session_id = 42;
  EXPECT_FALSE(node::check_compatible(p.l, p.f));
}

TEST(Compatibility, RoundingNoiseInGainsIsTolerated) {
  auto p = pair();
  p.f.lambda = 1.4 * (1 + 1e-12);
  EXPECT_FALSE(node::check_compatible(p.l, p.f));
  p.f.lambda = 1.4 * (1 + 1e-6);
  EXPECT_TRUE(node::check_compatible(p.l, p.f));
}

TEST(Compatibility, MessageGivesBothValues) {
  auto p = pair();
  p.f.lambda = 1.2;
  EXPECT_EQ(node::check_compatible(p.l, p.f)->message(), "lambda: ours 1.4, peer 1.2");
}

}  // namespace
