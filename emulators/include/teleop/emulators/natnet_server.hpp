// Emulated OptiTrack Motive server: answers NAT_CONNECT with SERVERINFO, NAT_REQUEST_MODELDEF
// with the model definitions, NAT_REQUEST commands (natnet_commands.hpp: "Bitstream,M.m"
// switches the stream version), tracks unicast clients (keep-alive), and streams FRAMEOFDATA unicast and/or multicast
// with configurable noise, latency and dropouts. Its high-resolution clock runs at clock_hz with an offset from the
// host clock, so clients must estimate the offset to stamp frames correctly.
#pragma once

#include <netinet/in.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_types.hpp"

namespace teleop::emulators {

struct NatNetServerConfig {
  std::string bind_address{"127.0.0.1"};
  std::uint16_t command_port{bridge::natnet::kCommandPort};
  bool multicast{false};
  std::string multicast_group{bridge::natnet::kDefaultMulticastGroup};
  std::uint16_t data_port{bridge::natnet::kDataPort};
  bridge::natnet::Version version{4, 1, 0, 0};         // must be supported (the constructor checks)
  bridge::natnet::ModelDefinitions model_definitions;  // served on NAT_REQUEST_MODELDEF
  double noise_m{0.0002};                              // per-axis Gaussian position noise
  double latency_s{0.004};                             // exposure -> transmit
  double dropout{0.0};                                 // probability a frame is not sent
  double occlusion{0.0};                               // probability a marker is flagged occluded in a frame
  std::uint64_t clock_hz{10'000'000};
  double clock_offset_s{1000.0};  // server clock = host steady clock - this
  std::uint32_t seed{1};
};

class NatNetServer {
 public:
  explicit NatNetServer(NatNetServerConfig cfg);
  ~NatNetServer();
  NatNetServer(const NatNetServer&) = delete;
  NatNetServer& operator=(const NatNetServer&) = delete;

  [[nodiscard]] std::uint16_t command_port() const noexcept { return bound_port_; }  // actual (0 = ephemeral)
  // Handles commands and sends frames that are due. Call often (>= frame rate).
  void service(std::chrono::steady_clock::time_point now);
  // Queues truth captured at `exposure` (host clock) for sending after the latency.
  void publish(const bridge::natnet::FrameOfData& truth, std::chrono::steady_clock::time_point exposure);
  // A camera frame that is not streamed (fault injection: frames dropped for a while). Its
  // number is used up, as Motive's are, so a client sees the gap.
  void skip_frame() noexcept {
    ++frame_number_;
    ++frames_dropped_;
  }
  // Fault injection: the stream (and SERVERINFO) switches to `v` now, as Motive after a change
  // of its streaming settings; no client is told. `v` must be supported.
  void set_stream_version(bridge::natnet::Version v) noexcept { stream_ = v; }

  [[nodiscard]] std::size_t clients() const noexcept { return clients_.size(); }
  [[nodiscard]] std::uint32_t frames_sent() const noexcept { return frames_sent_; }
  [[nodiscard]] std::uint32_t frames_dropped() const noexcept { return frames_dropped_; }
  // What frames are written in now: the configured version until a "Bitstream,M.m" switch.
  [[nodiscard]] bridge::natnet::Version stream_version() const noexcept { return stream_; }
  [[nodiscard]] std::uint32_t model_definitions_sent() const noexcept { return modeldefs_sent_; }

 private:
  struct Pending {
    std::chrono::steady_clock::time_point due;
    bridge::natnet::FrameOfData frame;
  };
  [[nodiscard]] std::uint64_t ticks(std::chrono::steady_clock::time_point t) const noexcept;
  void answer(const std::uint8_t* data, std::size_t n, const sockaddr_in& from);
  void reply(const std::vector<std::uint8_t>& pkt, const sockaddr_in& to) const noexcept;

  NatNetServerConfig cfg_;
  int fd_{-1};
  std::uint16_t bound_port_{0};
  std::vector<sockaddr_in> clients_;
  std::deque<Pending> pending_;
  std::mt19937 rng_;
  std::int32_t frame_number_{0};
  std::uint32_t frames_sent_{0};
  std::uint32_t frames_dropped_{0};
  std::uint32_t modeldefs_sent_{0};
  bridge::natnet::Version stream_;
};

}  // namespace teleop::emulators
