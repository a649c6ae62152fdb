// teleop_natnet_emulator as a process over real UDP, as Motive behaves: NAT_REQUEST_MODELDEF
// answered in each supported version (names -> ids, rigid bodies configured by name),
// "Bitstream,M.m" switching the frame layout byte for byte or refused with a response, and
// the command line refusing an unsupported --natnet-version with exit code 2.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_client.hpp"

extern char** environ;

namespace tb = teleop::bridge;
namespace bn = teleop::bridge::natnet;
using namespace std::chrono_literals;

namespace {

std::uint16_t test_port(int k) { return static_cast<std::uint16_t>(31000 + (::getpid() * 7 + k) % 9000); }

// A child process started by this test, stopped by its pid; stderr captured.
struct Process {
  pid_t pid{-1};
  int err_fd{-1};
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  explicit Process(std::vector<std::string> args) {
    int p[2];
    EXPECT_EQ(::pipe(p), 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[1], 2);
    posix_spawn_file_actions_addclose(&fa, p[0]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(::posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    ::close(p[1]);
    err_fd = p[0];
  }
  int wait_exit() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string stderr_text() {
    std::string s;
    char buf[512];
    for (ssize_t n; (n = ::read(err_fd, buf, sizeof(buf))) > 0;) s.append(buf, static_cast<std::size_t>(n));
    return s;
  }
  ~Process() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      (void)wait_exit();
    }
    if (err_fd >= 0) ::close(err_fd);
  }
};

Process emulator(std::uint16_t port, const std::string& version) {
  return Process({TELEOP_NATNET_EMULATOR, "--mode", "spatial", "--segments", "2", "--port", std::to_string(port),
                  "--natnet-version", version, "--rate", "100", "--noise", "0", "--duration-s", "20"});
}

// A bare NatNet peer for byte-level checks: our own datagrams, nothing of NatNetClient.
struct RawPeer {
  int fd{-1};
  sockaddr_in server{};
  explicit RawPeer(std::uint16_t port) {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    server = a;
    server.sin_port = htons(port);
  }
  ~RawPeer() { ::close(fd); }
  void send(std::uint16_t id, const std::string& text = {}) {
    std::vector<std::uint8_t> b(4);
    const auto n = static_cast<std::uint16_t>(text.empty() ? 0 : text.size() + 1);
    std::memcpy(b.data(), &id, 2);
    std::memcpy(b.data() + 2, &n, 2);
    if (n) b.insert(b.end(), text.c_str(), text.c_str() + n);
    (void)::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&server), sizeof(server));
  }
  // The next datagram with this id (others, e.g. frames, are passed over); empty on timeout.
  std::vector<std::uint8_t> next(std::uint16_t id, std::chrono::milliseconds timeout = 2000ms) {
    const auto end = tb::Clock::now() + timeout;
    std::vector<std::uint8_t> b(65536);
    while (tb::Clock::now() < end) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::recv(fd, b.data(), b.size(), 0);
      std::uint16_t got = 0;
      if (n >= 4) std::memcpy(&got, b.data(), 2);
      if (n >= 4 && got == id) return {b.begin(), b.begin() + n};
    }
    return {};
  }
  // Connects until SERVERINFO arrives (the emulator process may still be starting).
  bn::ServerInfo connect() {
    bn::ServerInfo info;
    for (int i = 0; i < 40; ++i) {
      send(bn::kConnect);
      const auto pkt = next(bn::kServerInfo, 100ms);
      bn::PacketView pv;
      if (!pkt.empty() && bn::parse_packet(pkt, pv) == bn::ParseError::kOk &&
          bn::parse_server_info(pv.payload, info) == bn::ParseError::kOk)
        return info;
    }
    ADD_FAILURE() << "no SERVERINFO";
    return info;
  }
  std::int32_t command(const std::string& text) {
    send(bn::kRequest, text);
    const auto pkt = next(bn::kResponse);
    bn::PacketView pv;
    bn::Response r;
    if (pkt.empty() || bn::parse_packet(pkt, pv) != bn::ParseError::kOk ||
        bn::parse_response(pv.payload, r) != bn::ParseError::kOk || !r.has_code) {
      ADD_FAILURE() << "no NAT_RESPONSE code for " << text;
      return -1;
    }
    return r.code;
  }
};

tb::NatNetClient client_for(std::uint16_t port, bn::Version requested = {}) {
  tb::NatNetConfig cc;
  cc.command_port = port;
  cc.connect_retry = 100ms;
  cc.requested_version = requested;
  return tb::NatNetClient(cc);
}

}  // namespace

TEST(NatNetEmulatorCommands, ModelDefinitionsNameTheRigidBodiesInEveryVersion) {
  for (const char* version : {"3.0", "3.1", "4.0", "4.1"}) {
    SCOPED_TRACE(version);
    const auto port = test_port(1);
    Process p = emulator(port, version);
    auto client = client_for(port);
    client.open();
    client.connect(tb::Clock::now() + 3s, true);
    const auto& defs = client.model_definitions();
    ASSERT_EQ(defs.rigid_bodies.size(), 3u);
    ASSERT_NE(defs.find_rigid_body("segment_2"), nullptr);
    EXPECT_EQ(defs.find_rigid_body("base")->id, 1);
    EXPECT_EQ(defs.find_rigid_body("segment_2")->id, 3);
    ASSERT_EQ(defs.marker_sets.size(), 1u);
    EXPECT_EQ(defs.marker_sets[0].marker_names.size(), 6u);
    const auto& m = defs.find_rigid_body("segment_1")->markers;
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[1].name, std::string(version)[0] == '4' ? "lateral" : "") << "marker names from 4.0";

    // The spatial estimator configured by name, resolved through the model definitions.
    std::vector<std::int32_t> ids;
    for (const char* name : {"base", "segment_1", "segment_2"}) ids.push_back(defs.find_rigid_body(name)->id);
    tb::ConfigurationEstimator est(tb::SpatialEstimatorConfig{ids, {}});
    int fresh = 0;
    const auto end = tb::Clock::now() + 1s;
    while (tb::Clock::now() < end && fresh < 20) {
      tb::StampedFrame f;
      if (!client.poll(f, 5ms)) continue;
      est.update(f.frame, f.exposure_host_s);
      fresh += est.estimate(f.exposure_host_s).status == tb::EstimateStatus::kFresh ? 1 : 0;
    }
    EXPECT_GE(fresh, 20);
    EXPECT_EQ(client.stats().parse_errors, 0u);
  }
}

TEST(NatNetEmulatorCommands, BitstreamSwitchChangesTheFrameLayoutByteForByte) {
  const auto port = test_port(2);
  Process p = emulator(port, "4.1");
  RawPeer peer(port);
  const bn::ServerInfo info = peer.connect();
  EXPECT_EQ(info.natnet, (bn::Version{4, 1, 0, 0}));
  auto frame_parses = [&](bn::Version as) {
    const auto pkt = peer.next(bn::kFrameOfData);
    bn::PacketView pv;
    bn::FrameOfData f;
    return !pkt.empty() && bn::parse_packet(pkt, pv) == bn::ParseError::kOk &&
           bn::parse_frame(pv.payload, as, f) == bn::ParseError::kOk && f.rigid_body_count == 3;
  };
  EXPECT_TRUE(frame_parses({4, 1, 0, 0}));
  EXPECT_EQ(peer.command("Bitstream,3.1"), 0);
  // Every frame after the answer is 3.1: read as 4.1 it fails, as 3.1 it parses.
  EXPECT_TRUE(frame_parses({3, 1, 0, 0}));
  EXPECT_FALSE(frame_parses({4, 1, 0, 0}));
  EXPECT_EQ(peer.command("Bitstream,4.0"), 0);
  EXPECT_TRUE(frame_parses({4, 0, 0, 0}));
  // The query reports what is streamed now; a reconnect's SERVERINFO too.
  peer.send(bn::kRequest, "Bitstream");
  const auto q = peer.next(bn::kResponse);
  ASSERT_GT(q.size(), 4u);
  EXPECT_STREQ(reinterpret_cast<const char*>(q.data() + 4), "Bitstream,4.0");
  EXPECT_EQ(peer.connect().natnet, (bn::Version{4, 0, 0, 0}));
}

TEST(NatNetEmulatorCommands, UnsupportedBitstreamIsRefusedWithAResponse) {
  const auto port = test_port(3);
  Process p = emulator(port, "4.1");
  RawPeer peer(port);
  (void)peer.connect();
  EXPECT_EQ(peer.command("Bitstream,4.2"), 1);
  EXPECT_EQ(peer.command("Bitstream,2.9"), 1);
  const auto pkt = peer.next(bn::kFrameOfData);  // still 4.1
  bn::PacketView pv;
  bn::FrameOfData f;
  ASSERT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kOk);
  EXPECT_EQ(bn::parse_frame(pv.payload, {4, 1, 0, 0}, f), bn::ParseError::kOk);
  peer.send(bn::kRequest, "NoSuchCommand");
  EXPECT_FALSE(peer.next(bn::kUnrecognizedRequest).empty());
  ::kill(p.pid, SIGTERM);
  EXPECT_EQ(p.wait_exit(), 0);
  EXPECT_NE(p.stderr_text().find("'Bitstream,4.2': not a supported version"), std::string::npos);
}

TEST(NatNetEmulatorCommands, ClientAsksForItsVersionAndParsesIt) {
  const auto port = test_port(4);
  Process p = emulator(port, "4.1");
  auto client = client_for(port, {4, 0, 0, 0});
  client.open();
  client.connect(tb::Clock::now() + 3s, false);
  EXPECT_EQ(client.bitstream(), tb::BitstreamState::kAccepted);
  EXPECT_EQ(client.stream_version(), (bn::Version{4, 0, 0, 0}));
  int frames = 0;
  const auto end = tb::Clock::now() + 1s;
  while (tb::Clock::now() < end && frames < 30) {
    tb::StampedFrame f;
    frames += client.poll(f, 5ms) ? 1 : 0;
  }
  EXPECT_GE(frames, 30);
  EXPECT_EQ(client.stats().parse_errors, 0u);
}

TEST(NatNetEmulatorCommands, ClientReportsARefusedSwitchNamingTheField) {
  const auto port = test_port(5);
  Process p = emulator(port, "3.1");  // Motive 2.x: no Bitstream command
  auto client = client_for(port, {4, 1, 0, 0});
  client.open();
  try {
    client.connect(tb::Clock::now() + 3s, false);
    FAIL() << "a 3.1 server cannot switch to 4.1";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("requested_version"), std::string::npos) << what;
    EXPECT_NE(what.find("only a 4.x server"), std::string::npos) << what;
  }
  EXPECT_EQ(client.bitstream(), tb::BitstreamState::kRefused);
  auto bad = client_for(port, {4, 2, 0, 0});
  try {
    bad.open();
    FAIL() << "4.2 is not supported";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("requested_version: NatNet 4.2 is not supported"), std::string::npos)
        << e.what();
  }
}

TEST(NatNetEmulatorCommands, CommandLinesRefuseUnsupportedVersionsWithExit2) {
  for (const char* v : {"4.2", "2.9", "4", "latest"}) {
    Process natnet({TELEOP_NATNET_EMULATOR, "--natnet-version", v, "--duration-s", "1"});
    EXPECT_EQ(natnet.wait_exit(), 2) << v;
    const std::string err = natnet.stderr_text();
    EXPECT_NE(err.find("--natnet-version: "), std::string::npos) << err;
    EXPECT_NE(err.find("supported: 3.0, 3.1, 4.0, 4.1"), std::string::npos) << err;
  }
  Process pneumatic({TELEOP_PNEUMATIC_EMULATOR, "--natnet", "--natnet-version", "4.2", "--link",
                     "/tmp/teleop_natnet_version_" + std::to_string(::getpid()), "--duration-s", "1"});
  EXPECT_EQ(pneumatic.wait_exit(), 2);
  EXPECT_NE(pneumatic.stderr_text().find("NatNet 4.2 is not supported"), std::string::npos);
  Process accepted({TELEOP_NATNET_EMULATOR, "--natnet-version", "4.0", "--port", std::to_string(test_port(6)),
                    "--duration-s", "0.2"});
  EXPECT_EQ(accepted.wait_exit(), 0);
}
