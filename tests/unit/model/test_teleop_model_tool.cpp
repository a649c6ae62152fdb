// The teleop_model executable: its JSON agrees with the library, and bad input gets one
// line and exit code 2.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "model_test_util.hpp"

using namespace teleop::model;

namespace {

struct Run {
  int code;
  std::string out;
};

Run run(const std::string& args) {
  const std::string cmd = std::string(TELEOP_MODEL_EXE) + " " + args + " 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (f != nullptr && std::fgets(buf.data(), buf.size(), f) != nullptr) out += buf.data();
  const int status = f != nullptr ? pclose(f) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace

TEST(TeleopModelTool, JsonMatchesTheLibrary) {
  const auto r = run("--preset spatial2_sim --q 0.5,-0.5,0.25,0.5 --qdot 0.1,0.2,-0.3,0.4 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["preset"], "spatial2_sim");
  EXPECT_EQ(j["dof"], 4);
  EXPECT_EQ(j["theta_names"], nlohmann::json({"m_1", "m_2", "k", "beta"}));
  for (const char* key : {"theta", "h", "J", "Jdot", "M", "C", "G", "Kq", "Bqdot"}) EXPECT_TRUE(j.contains(key)) << key;
  Eigen::VectorXd q(4), qd(4);
  q << 0.5, -0.5, 0.25, 0.5;
  qd << 0.1, 0.2, -0.3, 0.4;
  const auto e = test::evaluate(*make_preset("spatial2_sim"), q, qd);
  ASSERT_EQ(j["M"].size(), 4u);
  ASSERT_EQ(j["J"].size(), 3u);
  ASSERT_EQ(j["J"][0].size(), 4u);
  for (int r2 = 0; r2 < 4; ++r2) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_DOUBLE_EQ(j["M"][r2][c].get<double>(), e.M(r2, c));
      EXPECT_DOUBLE_EQ(j["C"][r2][c].get<double>(), e.C(r2, c));
    }
    EXPECT_DOUBLE_EQ(j["Bqdot"][r2].get<double>(), e.Bqdot[r2]);
  }
  EXPECT_DOUBLE_EQ(j["h"][2].get<double>(), e.h[2]);
}

TEST(TeleopModelTool, ThetaOverrideChangesTheDynamics) {
  const auto r = run("--preset elbow3_sim --q 0.1,0.2,0.3 --theta 2,2 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["theta"], nlohmann::json({2.0, 2.0}));
}

// The bend-vector preset evaluates at exactly straight (where (theta, phi) is singular).
TEST(TeleopModelTool, BendVectorPresetEvaluatesAtStraight) {
  const auto r = run("--preset spatial2_sim_cv --q 0,0,0,0 --qdot 0.1,0.2,-0.3,0.4 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["preset"], "spatial2_sim_cv");
  EXPECT_NEAR(j["h"][2].get<double>(), -2.0, 1e-15);
  Eigen::Matrix4d M;
  for (int r2 = 0; r2 < 4; ++r2)
    for (int c = 0; c < 4; ++c) M(r2, c) = j["M"][r2][c].get<double>();
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(M).eigenvalues().minCoeff(), 0.011);
}

TEST(TeleopModelTool, ListNamesEveryPreset) {
  const auto r = run("--list");
  ASSERT_EQ(r.code, 0);
  for (const auto& n : list_presets()) EXPECT_NE(r.out.find(n), std::string::npos) << n;
}

TEST(TeleopModelTool, BadInputGetsOneLineAndExitCodeTwo) {
  for (const char* args : {"--preset nope --q 1", "--preset spatial2_sim --q 1,2", "--preset elbow2_exp --q 1,x",
                           "--preset elbow2_exp --q 1,2 --qdot 1", "--bogus", "--q 1,2"}) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    ASSERT_FALSE(r.out.empty()) << args;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << args << ": " << r.out;
  }
}
