#include "teleop/emulators/natnet_server.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/emulators/natnet_commands.hpp"
#include "teleop/emulators/natnet_writer.hpp"

namespace teleop::emulators {

namespace bn = teleop::bridge::natnet;

NatNetServer::NatNetServer(NatNetServerConfig cfg) : cfg_(std::move(cfg)), rng_(cfg_.seed), stream_(cfg_.version) {
  bn::require_supported(cfg_.version, "natnet server: version", false);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("natnet server: socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(cfg_.command_port);
  if (::inet_pton(AF_INET, cfg_.bind_address.c_str(), &a.sin_addr) != 1)
    throw std::runtime_error("natnet server: bad bind address '" + cfg_.bind_address + "'");
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0)
    throw std::runtime_error(std::string("natnet server: bind: ") + std::strerror(errno));
  socklen_t len = sizeof(a);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  bound_port_ = ntohs(a.sin_port);
  if (cfg_.multicast) {
    in_addr iface{};
    ::inet_pton(AF_INET, cfg_.bind_address.c_str(), &iface);
    ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &iface, sizeof(iface));
    const unsigned char loop = 1;
    ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop));
  }
}

NatNetServer::~NatNetServer() {
  if (fd_ >= 0) ::close(fd_);
}

std::uint64_t NatNetServer::ticks(std::chrono::steady_clock::time_point t) const noexcept {
  const double s = std::chrono::duration<double>(t.time_since_epoch()).count() - cfg_.clock_offset_s;
  return s <= 0 ? 0 : static_cast<std::uint64_t>(s * static_cast<double>(cfg_.clock_hz));
}

void NatNetServer::publish(const bn::FrameOfData& truth, std::chrono::steady_clock::time_point exposure) {
  ++frame_number_;  // numbers advance even for dropped frames, as Motive's do
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng_) < cfg_.dropout) {
    ++frames_dropped_;
    return;
  }
  Pending p;
  p.frame = truth;
  p.frame.frame_number = frame_number_;
  std::normal_distribution<double> noise(0.0, cfg_.noise_m);
  for (std::uint16_t i = 0; i < p.frame.labeled_marker_count; ++i) {
    auto& m = p.frame.labeled_markers[i];
    for (auto& x : m.position) x += static_cast<float>(noise(rng_));
    m.occluded = u(rng_) < cfg_.occlusion;
    m.params = m.occluded ? 1 : 0;
  }
  for (std::uint16_t i = 0; i < p.frame.rigid_body_count; ++i) {
    for (auto& x : p.frame.rigid_bodies[i].position) x += static_cast<float>(noise(rng_));
  }
  p.frame.camera_mid_exposure_ticks = ticks(exposure);
  p.frame.timestamp_s = static_cast<double>(p.frame.camera_mid_exposure_ticks) / static_cast<double>(cfg_.clock_hz);
  p.due = exposure + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(cfg_.latency_s));
  pending_.push_back(p);
}

void NatNetServer::reply(const std::vector<std::uint8_t>& pkt, const sockaddr_in& to) const noexcept {
  (void)::sendto(fd_, pkt.data(), pkt.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
}

void NatNetServer::answer(const std::uint8_t* data, std::size_t n, const sockaddr_in& from) {
  bn::PacketView pv;
  if (bn::parse_packet({data, n}, pv) != bn::ParseError::kOk) return;
  auto same = [&](const sockaddr_in& c) {
    return c.sin_addr.s_addr == from.sin_addr.s_addr && c.sin_port == from.sin_port;
  };
  switch (pv.message_id) {
    case bn::kConnect: {
      if (!cfg_.multicast && std::none_of(clients_.begin(), clients_.end(), same)) clients_.push_back(from);
      std::uint8_t group[4] = {};
      ::inet_pton(AF_INET, cfg_.multicast_group.c_str(), group);
      // SERVERINFO names the version streamed now, so a client that (re)connects after a
      // "Bitstream" switch parses what it receives.
      reply(write_server_info_packet("teleop NatNet emulator", stream_, cfg_.clock_hz, cfg_.data_port, cfg_.multicast,
                                     group),
            from);
      break;
    }
    case bn::kDisconnect:
      std::erase_if(clients_, same);
      break;
    case bn::kKeepAlive:
      break;  // keeps NAT/firewall state (and Motive's client list) alive; no answer
    case bn::kRequestModelDef:
      reply(write_model_def_packet(cfg_.model_definitions, stream_), from);
      ++modeldefs_sent_;
      break;
    case bn::kRequest: {
      bn::Response text;  // the request string has the response's shape: NUL-terminated
      if (bn::parse_response(pv.payload, text) != bn::ParseError::kOk || text.has_code) {
        reply(write_empty_packet(bn::kUnrecognizedRequest), from);
        break;
      }
      const CommandAnswer a = answer_command(text.text, cfg_.version, stream_, cfg_.multicast);
      if (!a.log.empty()) std::fprintf(stderr, "natnet server: %s\n", a.log.c_str());
      // Answer first: frames after the reply are in the new layout, frames before it in the old.
      reply(a.packet, from);
      stream_ = a.stream;
      break;
    }
    default:
      reply(write_empty_packet(bn::kUnrecognizedRequest), from);
      break;
  }
}

void NatNetServer::service(std::chrono::steady_clock::time_point now) {
  std::uint8_t buf[2048];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = ::recvfrom(fd_, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < static_cast<ssize_t>(bn::kHeaderBytes)) break;
    answer(buf, static_cast<std::size_t>(n), from);
  }
  while (!pending_.empty() && pending_.front().due <= now) {
    auto& p = pending_.front();
    p.frame.camera_data_received_ticks = p.frame.camera_mid_exposure_ticks;
    p.frame.transmit_ticks = ticks(now);
    const auto pkt = write_frame_packet(p.frame, stream_);
    if (cfg_.multicast) {
      sockaddr_in g{};
      g.sin_family = AF_INET;
      g.sin_port = htons(cfg_.data_port);
      ::inet_pton(AF_INET, cfg_.multicast_group.c_str(), &g.sin_addr);
      (void)::sendto(fd_, pkt.data(), pkt.size(), 0, reinterpret_cast<sockaddr*>(&g), sizeof(g));
    }
    for (auto& c : clients_) (void)::sendto(fd_, pkt.data(), pkt.size(), 0, reinterpret_cast<sockaddr*>(&c), sizeof(c));
    ++frames_sent_;
    pending_.pop_front();
  }
}

}  // namespace teleop::emulators
