// The calls the follower makes from its 1 kHz loop allocate nothing: duty encoding and
// sending, link servicing, deframing, NatNet parsing and the client's receive path (SERVERINFO,
// the "Bitstream" request and its NAT_RESPONSE, frames), estimation, torque->PWM. MODELDEF is
// parsed only in NatNetClient::connect(), at start-up, and allocates there.
#include <gtest/gtest.h>

#include <thread>

#include "natnet_bytes.hpp"
#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/bridge/pneumatic_link.hpp"
#include "teleop/bridge/torque_map.hpp"
#include "teleop/emulators/natnet_server.hpp"
#include "teleop/emulators/natnet_writer.hpp"
#include "teleop/emulators/pty_board.hpp"
#include "teleop/emulators/rig_geometry.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
using namespace std::chrono_literals;
using teleop::testing::AllocationScope;

TEST(RealTimePath, LinkSendAndServiceDoNotAllocate) {
  const std::string path = "/tmp/teleop_pty_alloc_" + std::to_string(::getpid());
  em::PtyBoard board(em::PtyBoardConfig{path, 50});
  tb::PneumaticConfig cfg;
  cfg.device = path;
  cfg.board.segments = 3;
  tb::PneumaticLink link(cfg);
  const auto t0 = tb::Clock::now();
  auto ms = [&] { return static_cast<std::uint32_t>((tb::Clock::now() - t0) / 1ms); };
  for (int i = 0; i < 3000 && link.state() != tb::LinkState::kReady; ++i) {
    link.service(tb::Clock::now());
    board.step(ms());
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(link.state(), tb::LinkState::kReady);
  const double duty[3] = {0.3, -0.2, 0.1};
  std::uint64_t allocations = 0;
  for (int i = 0; i < 200; ++i) {
    {
      AllocationScope scope;
      (void)link.send_duties(duty, tb::Clock::now());
      link.service(tb::Clock::now());
      allocations += scope.count();
    }
    board.step(ms());
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(link.telemetry().valid) << "telemetry must have flowed, or the loop proved nothing";
}

TEST(RealTimePath, ParseEstimateAndMapDoNotAllocate) {
  em::RigGeometry g;
  tb::PlanarEstimatorConfig pc;
  for (int k = 0; k <= 3; ++k) pc.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
  tb::ConfigurationEstimator est(pc);
  tb::Calibration cal;
  cal.segments.resize(3);
  const tb::TorqueToPwm map(cal);
  const double q[3] = {0.2, 0.1, -0.3};
  tb::natnet::FrameOfData truth;
  em::planar_frame(g, q, truth);
  const auto pkt = em::write_frame_packet(truth, {4, 1, 0, 0});
  static tb::natnet::FrameOfData parsed;
  double sink = 0;
  AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    tb::natnet::PacketView pv;
    ASSERT_EQ(tb::natnet::parse_packet(pkt, pv), tb::natnet::ParseError::kOk);
    ASSERT_EQ(tb::natnet::parse_frame(pv.payload, {4, 1, 0, 0}, parsed), tb::natnet::ParseError::kOk);
    est.update(parsed, i * 0.008);
    const auto& e = est.estimate(i * 0.008);
    for (int s = 0; s < 3; ++s) sink += map.duty(s, e.q[s]);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_NE(sink, 0.0);
}

TEST(RealTimePath, ClientPollThroughBitstreamSwitchDoesNotAllocate) {
  em::RigGeometry g;
  em::NatNetServerConfig sc;
  sc.command_port = 0;
  sc.latency_s = 0;
  sc.noise_m = 0;
  sc.model_definitions = em::rig_model_definitions(g, 4);
  em::NatNetServer server(sc);  // streams 4.1
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  cc.connect_retry = 20ms;
  cc.requested_version = {3, 1, 0, 0};
  tb::NatNetClient client(cc);
  client.open();
  const double q[3] = {0.2, 0.1, -0.3};
  tb::natnet::FrameOfData truth;
  em::planar_frame(g, q, truth);
  auto frame = std::make_unique<tb::StampedFrame>();
  std::uint64_t allocations = 0;
  int frames = 0;
  for (int i = 0; i < 400 && frames < 50; ++i) {
    const auto now = std::chrono::steady_clock::now();
    server.publish(truth, now);  // the server allocates; only the client is measured
    server.service(now);
    AllocationScope scope;
    frames += client.poll(*frame, 2ms) ? 1 : 0;
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(client.bitstream(), tb::BitstreamState::kAccepted) << "the switch must have happened inside poll()";
  EXPECT_EQ(client.stream_version(), (tb::natnet::Version{3, 1, 0, 0}));
  EXPECT_GE(frames, 50);
}
