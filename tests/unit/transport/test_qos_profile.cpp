// The QoS profile parser: the shipped file, the built-in profile and the error messages.
#include "teleop/transport/qos.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>

namespace tp = teleop::transport;

namespace {

const char* kValidSection = R"(
reliability: reliable
durability: transient_local
history: keep_last
depth: 3
deadline_ms: 2.5
liveliness: manual_by_topic
lease_ms: infinite
)";

std::string error_of(const std::string& yaml) {
  try {
    (void)tp::parse_topic_qos(YAML::Load(yaml), "f.yaml: qos.state");
  } catch (const tp::QosConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  return s.replace(s.find(from), from.size(), to);
}

}  // namespace

TEST(TransportQosProfile, ShippedDefaultFileEqualsBuiltinProfile) {
  const tp::QosProfile file = tp::load_qos_profile(TELEOP_SOURCE_DIR "/deploy/qos/default.yaml");
  EXPECT_EQ(file, tp::default_qos_profile());
  for (const char* c : {tp::kQosState, tp::kQosAnnounce, tp::kQosMonitor, tp::kQosClockSync, tp::kQosPing}) {
    EXPECT_NO_THROW((void)file.at(c)) << c;
  }
}

TEST(TransportQosProfile, AnnounceIsReliableTransientLocal) {
  const tp::QosProfile profile = tp::default_qos_profile();
  const tp::TopicQos& q = profile.at(tp::kQosAnnounce);
  EXPECT_EQ(q.reliability, tp::Reliability::reliable);
  EXPECT_EQ(q.durability, tp::Durability::transient_local);
}

TEST(TransportQosProfile, SectionParsesEveryPolicy) {
  const tp::TopicQos q = tp::parse_topic_qos(YAML::Load(kValidSection), "x");
  EXPECT_EQ(q.reliability, tp::Reliability::reliable);
  EXPECT_EQ(q.durability, tp::Durability::transient_local);
  EXPECT_EQ(q.history, tp::HistoryKind::keep_last);
  EXPECT_EQ(q.depth, 3);
  EXPECT_EQ(q.deadline_ns, 2'500'000);
  EXPECT_EQ(q.liveliness, tp::LivelinessKind::manual_by_topic);
  EXPECT_EQ(q.lease_ns, tp::kInfinite);
}

TEST(TransportQosProfile, SectionEmbeddedInAnotherDocumentParses) {
  // The delay emulator's profile embeds the same per-topic format under its own keys.
  const YAML::Node doc = YAML::Load(
      std::string("emulator:\n  forward:\n    qos:\n") +
      replace(replace(replace(replace(replace(replace(replace(kValidSection, "reliability", "      reliability"),
                                                      "durability", "      durability"),
                                              "history", "      history"),
                                      "depth", "      depth"),
                              "deadline_ms", "      deadline_ms"),
                      "liveliness", "      liveliness"),
              "lease_ms", "      lease_ms"));
  const tp::TopicQos q = tp::parse_topic_qos(doc["emulator"]["forward"]["qos"], "emu.yaml: emulator.forward.qos");
  EXPECT_EQ(q.depth, 3);
}

TEST(TransportQosProfile, MissingPolicyNamesFileAndField) {
  const std::string msg = error_of(replace(kValidSection, "durability: transient_local\n", ""));
  EXPECT_NE(msg.find("f.yaml: qos.state.durability"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST(TransportQosProfile, BadEnumValueListsTheChoices) {
  const std::string msg = error_of(replace(kValidSection, "reliability: reliable", "reliability: sometimes"));
  EXPECT_NE(msg.find("qos.state.reliability"), std::string::npos) << msg;
  EXPECT_NE(msg.find("best_effort|reliable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'sometimes'"), std::string::npos) << msg;
}

TEST(TransportQosProfile, UnknownFieldIsAnError) {
  const std::string msg = error_of(std::string(kValidSection) + "relability: reliable\n");
  EXPECT_NE(msg.find("qos.state.relability"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown field"), std::string::npos) << msg;
}

TEST(TransportQosProfile, NonPositiveDepthAndDurationsAreRejected) {
  EXPECT_NE(error_of(replace(kValidSection, "depth: 3", "depth: 0")).find("qos.state.depth"), std::string::npos);
  EXPECT_NE(error_of(replace(kValidSection, "depth: 3", "depth: three")).find("expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kValidSection, "deadline_ms: 2.5", "deadline_ms: -1")).find("qos.state.deadline_ms"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kValidSection, "lease_ms: infinite", "lease_ms: forever")).find("qos.state.lease_ms"),
            std::string::npos);
}

TEST(TransportQosProfile, FileErrorsNameTheFile) {
  const std::string path = testing::TempDir() + "/bad_qos.yaml";
  std::ofstream(path) << "qos:\n  state:\n    reliability: reliable\n";
  try {
    (void)tp::load_qos_profile(path);
    FAIL() << "no error";
  } catch (const tp::QosConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": qos.state.durability"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW((void)tp::load_qos_profile(path), tp::QosConfigError);  // missing file
  try {
    (void)tp::load_qos_profile(testing::TempDir());
    FAIL() << "a directory was read as a QoS file";
  } catch (const tp::QosConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": is a directory, not a file"), std::string::npos) << e.what();
  }
}

TEST(TransportQosProfile, MissingTopicClassIsNamed) {
  tp::QosProfile p;
  try {
    (void)p.at("state");
    FAIL();
  } catch (const tp::QosConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'state'"), std::string::npos);
  }
}
