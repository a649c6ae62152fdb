#include <gtest/gtest.h>

#include <fstream>

#include "teleop/delay_emulator/profile.hpp"

namespace {
using namespace teleop;
const std::string kRoot = TELEOP_SOURCE_DIR;

std::string write(const std::string& name, const std::string& text) {
  const std::string p = std::string(TELEOP_TEST_TMP) + "/" + name;
  std::ofstream(p) << text;
  return p;
}

TEST(EmulatorProfile, DissertationProfileHasTheThesisDelays) {
  const auto p = delay_emulator::load_profile(kRoot + "/deploy/profiles/dissertation.yaml");
  const auto& s = p.topics.at("state");
  EXPECT_DOUBLE_EQ(s.links.leader_to_follower.delay_s, 0.3);
  EXPECT_DOUBLE_EQ(s.links.follower_to_leader.delay_s, 0.4);
  EXPECT_EQ(s.qos.reliability, transport::Reliability::best_effort);
  EXPECT_EQ(p.topics.at("announce").qos.durability, transport::Durability::transient_local);
  EXPECT_NE(s.links.leader_to_follower.seed, s.links.follower_to_leader.seed);
}

TEST(EmulatorProfile, EveryShippedProfileLoads) {
  for (const char* f : {"dissertation", "short", "lossy"})
    EXPECT_NO_THROW((void)delay_emulator::load_profile(kRoot + "/deploy/profiles/" + f + ".yaml")) << f;
}

TEST(EmulatorProfile, SeedOverrideChangesEveryDirection) {
  const auto a = delay_emulator::load_profile(kRoot + "/deploy/profiles/lossy.yaml");
  const auto b = delay_emulator::load_profile(kRoot + "/deploy/profiles/lossy.yaml", 100);
  EXPECT_NE(a.topics.at("state").links.leader_to_follower.seed, b.topics.at("state").links.leader_to_follower.seed);
  EXPECT_EQ(b.seed, 100u);
}

void expect_error(const std::string& text, const std::string& needle) {
  const auto p = write("bad.yaml", text);
  try {
    (void)delay_emulator::load_profile(p);
    FAIL() << "accepted: " << text;
  } catch (const delay_emulator::ProfileError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

constexpr const char* kQos =
    "{reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, "
    "liveliness: automatic, lease_ms: 1000}";

TEST(EmulatorProfile, MalformedProfilesNameTheField) {
  expect_error("topics: {clock_sync: {qos: " + std::string(kQos) + "}}", "topics.clock_sync");
  expect_error("topics: {state: {leader_to_follower: {delay_ms: 1}}}", "topics.state.qos");
  expect_error("topics: {state: {qos: " + std::string(kQos) + ", leader_to_follower: {delay_ms: -1}}}",
               "topics.state.leader_to_follower.delay");
  expect_error("topics: {state: {qos: " + std::string(kQos) + ", sideways: {}}}", "topics.state.sideways");
  expect_error("topicz: {}", "topicz");
  expect_error("seed: 1", "topics");
}

}  // namespace
