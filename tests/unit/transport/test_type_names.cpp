// Both vendors register the wire types under identical (ROS 2 style) names: the precondition
// for cross-vendor matching.
#include "teleop/transport/participant.hpp"

#include <gtest/gtest.h>

namespace tp = teleop::transport;

TEST(TransportTypeNames, IdenticalForBothVendorsAndRos2Style) {
  tp::ParticipantOptions fo;
  fo.vendor = tp::Vendor::fastdds;
  fo.domain_id = 231;  // unused by anything else: nothing is published here
  tp::ParticipantOptions co = fo;
  co.vendor = tp::Vendor::cyclonedds;
  tp::Participant f(fo), c(co);
  EXPECT_EQ(f.type_name<tp::TaskSpaceState>(), "teleop::msg::dds_::TaskSpaceState_");
  EXPECT_EQ(f.type_name<tp::SessionAnnounce>(), "teleop::msg::dds_::SessionAnnounce_");
  EXPECT_EQ(f.type_name<tp::MonitorReport>(), "teleop::msg::dds_::MonitorReport_");
  EXPECT_EQ(f.type_name<tp::ClockSync>(), "teleop::msg::dds_::ClockSync_");
  EXPECT_EQ(f.type_name<tp::OperatorCommand>(), "teleop::msg::dds_::OperatorCommand_");
  EXPECT_EQ(c.type_name<tp::TaskSpaceState>(), f.type_name<tp::TaskSpaceState>());
  EXPECT_EQ(c.type_name<tp::SessionAnnounce>(), f.type_name<tp::SessionAnnounce>());
  EXPECT_EQ(c.type_name<tp::MonitorReport>(), f.type_name<tp::MonitorReport>());
  EXPECT_EQ(c.type_name<tp::ClockSync>(), f.type_name<tp::ClockSync>());
  EXPECT_EQ(c.type_name<tp::OperatorCommand>(), f.type_name<tp::OperatorCommand>());
}

TEST(TransportVendor, ParsesOnlyTheTwoNames) {
  EXPECT_EQ(tp::parse_vendor("fastdds"), tp::Vendor::fastdds);
  EXPECT_EQ(tp::parse_vendor("cyclonedds"), tp::Vendor::cyclonedds);
  EXPECT_FALSE(tp::parse_vendor("opendds").has_value());
  EXPECT_STREQ(tp::to_string(tp::Vendor::cyclonedds), "cyclonedds");
}
