#include <gtest/gtest.h>

#include "teleop/sim/scenario.hpp"

using namespace teleop::sim;

namespace {
const char* kMinimal = R"(
name: t
duration_s: 1
leader:
  model: {preset: test_arm2}
  q0: [0.1, 0.2]
  K: 1
  theta0: [1, 1, 0, 0]
follower:
  model: {preset: test_arm3}
  q0: [0.1, 0.2, 0.3]
  K: [1, 2, 3]
  theta0: [1, 1, 1, 0, 0]
  robust: {gamma: 1, epsilon: 0.01}
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    (void)parse_scenario(text, "scn.yaml", sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ScenarioParse, MinimalFileGivesTypedStructs) {
  const Scenario s = parse_scenario(kMinimal, "scn.yaml");
  EXPECT_EQ(s.name, "t");
  ASSERT_TRUE(s.leader.has_value());
  EXPECT_EQ(s.follower.law.K.size(), 3);
  EXPECT_DOUBLE_EQ(s.follower.law.K[2], 3.0);
  EXPECT_DOUBLE_EQ(s.leader->law.K[1], 1.0);
  EXPECT_DOUBLE_EQ(s.follower.law.robust.gamma, 1.0);
  EXPECT_EQ(s.integrator, Integrator::kRk4);
}

TEST(ScenarioParse, UnknownKeyNamesFileAndDottedKey) {
  const std::string err = error_of(std::string(kMinimal) + "  robustt: {gamma: 1}\n");
  EXPECT_NE(err.find("scn.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("follower.robustt"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key"), std::string::npos) << err;
}

TEST(ScenarioParse, WrongTypeNamesKeyAndExpectedType) {
  const std::string err = error_of(kMinimal, {"follower.robust.gamma=lots"});
  EXPECT_NE(err.find("scn.yaml: follower.robust.gamma: expected a number"), std::string::npos) << err;
}

// yaml-cpp reads .nan and .inf as numbers; the loader refuses them naming the field (the
// scenario fuzz target found a theta0 of [.nan, ...] loaded: a NaN fails no range check).
TEST(ScenarioParse, NonFiniteNumbersAreRefusedNamingTheField) {
  for (const char* v : {".nan", ".inf", "-.inf"}) {
    const std::string x(v);
    EXPECT_NE(error_of(kMinimal, {"follower.theta0.0=" + x}).find("scn.yaml: follower.theta0: entry 0 is not a finite"),
              std::string::npos)
        << v;
    EXPECT_NE(error_of(kMinimal, {"leader.q0.1=" + x}).find("scn.yaml: leader.q0: entry 1 is not a finite"),
              std::string::npos)
        << v;
    EXPECT_NE(error_of(kMinimal, {"follower.K=" + x}).find("scn.yaml: follower.K: expected a number or a list"),
              std::string::npos)
        << v << ": " << error_of(kMinimal, {"follower.K=" + x});
    EXPECT_NE(error_of(kMinimal, {"follower.robust.gamma=" + x})
                  .find("scn.yaml: follower.robust.gamma: expected a "
                        "number, got a non-finite value"),
              std::string::npos)
        << v;
  }
}

TEST(ScenarioParse, SetOverridesDottedKeysAndListItems) {
  std::string text = std::string(kMinimal) +
                     "operator:\n  stiffness: 1\n  damping: 1\n  schedule:\n"
                     "    - {start_s: 1, end_s: 2, target: [0, 1]}\n";
  const Scenario s = parse_scenario(text, "scn.yaml",
                                    {"follower.robust.gamma=2.5", "law=atsbt", "leader.adaptive={Gamma: 3}",
                                     "follower.adaptive={Gamma: [1, 2, 3, 4, 5]}", "operator.schedule.0.end_s=4"});
  EXPECT_DOUBLE_EQ(s.follower.law.robust.gamma, 2.5);
  EXPECT_EQ(s.law, teleop::control::LawKind::kAdaptive);
  EXPECT_DOUBLE_EQ(s.follower.law.adaptive.gamma_diag[4], 5.0);
  EXPECT_DOUBLE_EQ(s.op.schedule[0].end_s, 4.0);
}

TEST(ScenarioParse, AdaptiveLawNeedsGamma) {
  const std::string err = error_of(kMinimal, {"law=atsbt"});
  EXPECT_NE(err.find("leader.adaptive"), std::string::npos) << err;
}

TEST(ScenarioParse, ListLengthIsChecked) {
  const std::string err = error_of(kMinimal, {"follower.K=[1, 2]"});
  EXPECT_NE(err.find("follower.K: expected 3 entries, got 2"), std::string::npos) << err;
}

TEST(ScenarioParse, MissingRequiredKey) {
  const std::string err = error_of("name: x\nfollower: {}\n");
  EXPECT_NE(err.find("duration_s: required key missing"), std::string::npos) << err;
}

TEST(ScenarioParse, PlantRateMustBeMultipleOfControlRate) {
  const std::string err = error_of(kMinimal, {"plant_rate_hz=1500"});
  EXPECT_NE(err.find("plant_rate_hz"), std::string::npos) << err;
}
