#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "teleop/delay/profile_yaml.hpp"
#include "teleop/delay/trace.hpp"

using namespace teleop::delay;

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(TELEOP_DELAY_TEST_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Trace, ParsesUnitsCommentsAndLosses) {
  std::istringstream in("# header\n12.5\n800us\n0.3s\n\nlost\n4ms # comment\n-\n");
  const auto t = parse_trace(in, "t.txt");
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t[0], 0.0125);
  EXPECT_DOUBLE_EQ(t[1], 0.0008);
  EXPECT_DOUBLE_EQ(t[2], 0.3);
  EXPECT_LT(t[3], 0.0);
  EXPECT_DOUBLE_EQ(t[4], 0.004);
  EXPECT_LT(t[5], 0.0);
}

TEST(Trace, ErrorNamesFileAndLine) {
  std::istringstream bad_unit("1\n2\n3 min\n");
  EXPECT_NE(error_of([&] { (void)parse_trace(bad_unit, "d.txt"); }).find("d.txt:3: unknown unit 'min'"),
            std::string::npos);
  std::istringstream negative("1\n-4\n");
  EXPECT_NE(error_of([&] { (void)parse_trace(negative, "d.txt"); }).find("d.txt:2:"), std::string::npos);
  std::istringstream junk("abc\n");
  EXPECT_NE(error_of([&] { (void)parse_trace(junk, "d.txt"); }).find("d.txt:1:"), std::string::npos);
  EXPECT_NE(error_of([] { (void)load_trace("/nonexistent/trace.txt"); }).find("cannot open"), std::string::npos);
}

TEST(Profile, ParsesBothDirectionsWithUnitsAndTrace) {
  write_file("trace_a.txt", "10\n20\nlost\n");
  const std::string path = write_file("profile_ok.yaml", R"(
scenario:
  link:
    leader_to_follower:
      delay_s: 0.3
      jitter: {kind: normal, sigma_ms: 5, correlation: 0.5, clip_ms: 20}
      loss: {kind: gilbert_elliott, p_good_bad: 0.01, p_bad_good: 0.3, loss_bad: 0.9}
      duplicate: {p: 0.01, gap_ms: 1}
      reorder: true
      bandwidth: {rate_kbit_per_s: 800, bucket_bytes: 3000, queue_limit_ms: 50}
      seed: 7
    follower_to_leader:
      trace: {file: trace_a.txt, loop: false}
)");
  const LinkProfiles p = load_link_profiles(path, "scenario.link");
  const auto& a = p.leader_to_follower;
  EXPECT_DOUBLE_EQ(a.delay_s, 0.3);
  EXPECT_EQ(a.jitter.kind, JitterKind::kNormal);
  EXPECT_DOUBLE_EQ(a.jitter.sigma_s, 0.005);
  EXPECT_DOUBLE_EQ(a.jitter.clip_s, 0.02);
  EXPECT_EQ(a.loss.kind, LossKind::kGilbertElliott);
  EXPECT_DOUBLE_EQ(a.loss.loss_bad, 0.9);
  EXPECT_DOUBLE_EQ(a.duplicate_gap_s, 0.001);
  EXPECT_TRUE(a.allow_reorder);
  EXPECT_DOUBLE_EQ(a.bandwidth.rate_bytes_per_s, 100000.0);
  EXPECT_DOUBLE_EQ(a.bandwidth.queue_limit_s, 0.05);
  EXPECT_EQ(a.seed, 7u);
  const auto& b = p.follower_to_leader;
  ASSERT_EQ(b.trace.delay_s.size(), 3u);
  EXPECT_FALSE(b.trace.loop);
  EXPECT_EQ(b.seed, 2u);  // default seed differs per direction
}

TEST(Profile, ErrorsNameFileFieldAndReason) {
  const auto check = [](const std::string& name, const std::string& body, const std::string& expect) {
    const std::string path = write_file(name, body);
    const std::string e = error_of([&] { (void)load_link_profiles(path, "link"); });
    EXPECT_NE(e.find(path), std::string::npos) << e;
    EXPECT_NE(e.find(expect), std::string::npos) << e;
  };
  check("p1.yaml", "link:\n  leader_to_follower:\n    delay_s: -1\n", "link.leader_to_follower.delay_s: must be >= 0");
  check("p2.yaml", "link:\n  leader_to_follower:\n    dealy_s: 1\n", "link.leader_to_follower.dealy_s: unknown field");
  check("p3.yaml", "link:\n  follower_to_leader:\n    jitter: {kind: gamma}\n",
        "link.follower_to_leader.jitter.kind: unknown jitter kind");
  check("p4.yaml", "link:\n  leader_to_follower:\n    loss: {kind: iid, p: 1.5}\n",
        "loss.p: probability must be in [0, 1]");
  check("p5.yaml", "link:\n  leader_to_follower:\n    delay_s: 1\n    delay_ms: 2\n", "not both");
  check("p6.yaml", "link:\n  leader_to_follower:\n    trace: missing.txt\n", "link.leader_to_follower.trace: ");
  check("p7.yaml", "link:\n  leader_to_follower:\n    delay_s: abc\n", "delay_s: expected a number");
  check("p8.yaml", "other: 1\n", "link: section not found");
  check("p9.yaml", "link:\n  leader_to_follower:\n    jitter: {kind: uniform, min_ms: 5, max_ms: 1}\n", "max >= min");
}

TEST(Profile, PlayoutSettingsParsedAndChecked) {
  const auto pc = parse_playout_config(
      YAML::Load("{bridge: extrapolate, max_extrapolation_ms: 15, interpolate: true, capacity: 512, period_ms: 2}"),
      "s.yaml", "playout");
  EXPECT_EQ(pc.bridge, BridgeMode::kExtrapolate);
  EXPECT_DOUBLE_EQ(pc.max_extrapolation_s, 0.015);
  EXPECT_TRUE(pc.interpolate);
  EXPECT_EQ(pc.capacity, 512u);
  EXPECT_DOUBLE_EQ(pc.period_s, 0.002);
  const std::string e = error_of([] { (void)parse_playout_config(YAML::Load("{bridge: wait}"), "s.yaml", "playout"); });
  EXPECT_NE(e.find("s.yaml: playout.bridge: unknown bridge 'wait'"), std::string::npos) << e;
}
