// NatNetClient against the emulated Motive server over loopback UDP: connect, SERVERINFO,
// frames in 3.1, 4.0 and 4.1, a "Bitstream" switch, rigid-body names resolved by HardwarePlant, camera mid-exposure
// stamped on the host clock, dropouts, multicast.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "teleop/bridge/hardware_plant.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/emulators/natnet_server.hpp"
#include "teleop/emulators/rig_geometry.hpp"
#include "teleop/testing/free_port.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
using namespace std::chrono_literals;

namespace {

struct StreamResult {
  std::uint32_t frames{0};
  double worst_exposure_error_s{0};
  double mean_latency_s{0};
  tb::StampedFrame last;
};

// Publishes at ~100 Hz for `duration`, polling the client between frames.
StreamResult stream(em::NatNetServer& server, tb::NatNetClient& client, std::chrono::milliseconds duration) {
  StreamResult run;
  em::RigGeometry g;
  const double q[3] = {0.2, -0.1, 0.3};
  teleop::bridge::natnet::FrameOfData truth;
  em::planar_frame(g, q, truth);
  std::vector<double> exposures;  // host seconds of every published frame, by frame number
  const auto end = std::chrono::steady_clock::now() + duration;
  auto next = std::chrono::steady_clock::now();
  double latency_sum = 0;
  std::uint32_t latency_n = 0;
  while (std::chrono::steady_clock::now() < end) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next) {
      server.publish(truth, now);
      exposures.push_back(tb::to_seconds(now));
      next += 10ms;
    }
    server.service(now);
    tb::StampedFrame f;
    if (client.poll(f, 1ms)) {
      ++run.frames;
      run.last = f;
      const auto n = static_cast<std::size_t>(f.frame.frame_number);
      if (f.exposure_valid && n >= 1 && n <= exposures.size() && client.clock_offset().samples() > 20) {
        run.worst_exposure_error_s =
            std::max(run.worst_exposure_error_s, std::abs(f.exposure_host_s - exposures[n - 1]));
        latency_sum += f.latency_s;
        ++latency_n;
      }
    }
  }
  run.mean_latency_s = latency_n ? latency_sum / latency_n : 0;
  return run;
}

em::NatNetServerConfig server_config(teleop::bridge::natnet::Version v) {
  em::NatNetServerConfig c;
  c.command_port = 0;  // ephemeral: tests never collide
  c.version = v;
  c.latency_s = 0.020;
  c.noise_m = 0;
  return c;
}

}  // namespace

TEST(NatNetClient, UnicastConnectGetsServerInfoAndFrames41) {
  em::NatNetServer server(server_config({4, 1, 0, 0}));
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  tb::NatNetClient client(cc);
  client.open();
  const StreamResult run = stream(server, client, 1500ms);
  ASSERT_TRUE(client.server_info().has_value());
  EXPECT_EQ(client.server_info()->natnet.major, 4);
  EXPECT_EQ(client.server_info()->clock_frequency_hz, 10000000u);
  EXPECT_GT(run.frames, 50u);
  EXPECT_EQ(client.stats().parse_errors, 0u);
  EXPECT_EQ(run.last.frame.labeled_marker_count, 8);
  EXPECT_EQ(run.last.frame.rigid_body_count, 4);
  EXPECT_EQ(server.clients(), 1u);
}

TEST(NatNetClient, ParsesNatNet31StreamToo) {
  em::NatNetServer server(server_config({3, 1, 0, 0}));
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  tb::NatNetClient client(cc);
  client.open();
  const StreamResult run = stream(server, client, 800ms);
  EXPECT_GT(run.frames, 20u);
  EXPECT_EQ(client.stats().parse_errors, 0u);
  EXPECT_EQ(run.last.frame.labeled_marker_count, 8);
}

TEST(NatNetClient, StampsCameraExposureOnHostClockNotReceiveTime) {
  // The server's clock is 1000 s behind the host's and frames leave 20 ms after exposure.
  em::NatNetServer server(server_config({4, 1, 0, 0}));
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  tb::NatNetClient client(cc);
  client.open();
  const StreamResult run = stream(server, client, 1500ms);
  ASSERT_GT(run.frames, 50u);
  std::printf("exposure time error: worst %.3f ms; mean exposure->receive latency %.3f ms\n",
              run.worst_exposure_error_s * 1e3, run.mean_latency_s * 1e3);
  // Stamping with the receive time would be >= 20 ms off; the offset estimate leaves the
  // loopback latency's minimum (tens of microseconds) plus scheduling noise.
  EXPECT_LT(run.worst_exposure_error_s, 0.005);
  EXPECT_GT(run.mean_latency_s, 0.015);
  EXPECT_NEAR(client.clock_offset().offset_s(), 1000.0, 0.005);
}

TEST(NatNetClient, DropoutsShowAsFrameGaps) {
  auto sc = server_config({4, 1, 0, 0});
  sc.dropout = 0.3;
  em::NatNetServer server(sc);
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  tb::NatNetClient client(cc);
  client.open();
  const StreamResult run = stream(server, client, 800ms);
  EXPECT_GT(server.frames_dropped(), 0u);
  EXPECT_GT(client.stats().frame_gaps, 0u);
  EXPECT_GT(run.frames, 10u);
}

TEST(NatNetClient, MulticastJoinReceivesFrames) {
  auto sc = server_config({4, 1, 0, 0});
  sc.multicast = true;
  sc.data_port = teleop::testing::free_udp_port();
  sc.multicast_group = "239.255.42.99";
  em::NatNetServer server(sc);
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  cc.multicast = true;
  cc.data_port = sc.data_port;
  cc.local_address = "127.0.0.1";
  tb::NatNetClient client(cc);
  try {
    client.open();
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no multicast on this host: " << e.what();
  }
  const StreamResult run = stream(server, client, 800ms);
  if (run.frames == 0) GTEST_SKIP() << "multicast join succeeded but loopback delivery is disabled here";
  EXPECT_EQ(client.stats().parse_errors, 0u);
  EXPECT_TRUE(client.server_info().has_value());
  EXPECT_TRUE(client.server_info()->multicast);
}

TEST(NatNetClient, OpenRejectsBadAddressNamingTheField) {
  tb::NatNetConfig cc;
  cc.server_address = "not-an-ip";
  tb::NatNetClient client(cc);
  try {
    client.open();
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("server_address"), std::string::npos) << e.what();
  }
}

namespace {

// HardwarePlant::start against the in-process server, serviced from a thread while start()
// blocks. No board is attached: start() returns false after the deadline; names resolve first.
std::string start_with_names(const std::vector<std::string>& names) {
  em::RigGeometry g;
  auto sc = server_config({4, 1, 0, 0});
  sc.model_definitions = em::rig_model_definitions(g, 4);
  em::NatNetServer server(sc);
  std::atomic<bool> stop{false};
  std::thread service([&] {
    while (!stop) {
      server.service(std::chrono::steady_clock::now());
      std::this_thread::sleep_for(1ms);
    }
  });
  tb::HardwarePlantConfig h;
  h.serial.device = "/nonexistent/teleop_no_board";
  h.serial.board.segments = 3;
  h.calibration.segments.resize(3);
  h.natnet.command_port = server.command_port();
  h.natnet.connect_retry = 100ms;
  h.estimator = tb::SpatialEstimatorConfig{{0, 0, 0, 0}, {}};
  h.rigid_body_names = names;
  std::string error;
  try {
    tb::HardwarePlant plant(h);
    EXPECT_FALSE(plant.start(tb::Clock::now() + 1500ms));
    EXPECT_EQ(plant.mocap().model_definitions().rigid_bodies.size(), 4u);
  } catch (const std::exception& e) {
    error = e.what();
  }
  stop = true;
  service.join();
  return error;
}

}  // namespace

TEST(NatNetClient, HardwarePlantResolvesRigidBodyNamesFromModelDefinitions) {
  EXPECT_EQ(start_with_names({"base", "segment_1", "segment_2", "segment_3"}), "");
  const std::string e = start_with_names({"base", "segment_1", "segment_9", "segment_3"});
  EXPECT_NE(e.find("estimator.rigid_body_names[2]: 'segment_9' is not a rigid body in Motive's model definitions "
                   "(it has: base, segment_1, segment_2, segment_3)"),
            std::string::npos)
      << e;
}

TEST(NatNetClient, ParsesNatNet40StreamAndSwitchesBitstreamInProcess) {
  em::NatNetServer server(server_config({4, 0, 0, 0}));
  tb::NatNetConfig cc;
  cc.command_port = server.command_port();
  cc.connect_retry = 50ms;
  cc.requested_version = {4, 1, 0, 0};
  tb::NatNetClient client(cc);
  client.open();
  const StreamResult run = stream(server, client, 800ms);
  EXPECT_GT(run.frames, 20u);
  EXPECT_EQ(client.stats().parse_errors, 0u);
  EXPECT_EQ(client.bitstream(), tb::BitstreamState::kAccepted);
  EXPECT_EQ(server.stream_version(), (teleop::bridge::natnet::Version{4, 1, 0, 0}));
  EXPECT_EQ(client.stream_version(), server.stream_version());
}
