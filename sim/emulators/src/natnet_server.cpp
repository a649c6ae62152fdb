#include "teleop/sim/emulators/natnet_server.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "teleop/sim/emulators/natnet_writer.hpp"

namespace teleop::sim::emulators {

namespace bn = teleop::bridge::natnet;

NatNetServer::NatNetServer(NatNetServerConfig cfg) : cfg_(std::move(cfg)), rng_(cfg_.seed) {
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

void NatNetServer::service(std::chrono::steady_clock::time_point now) {
  std::uint8_t buf[2048];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = ::recvfrom(fd_, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 4) break;
    std::uint16_t id = 0;
    std::memcpy(&id, buf, 2);
    auto known = [&] {
      for (auto& c : clients_)
        if (c.sin_addr.s_addr == from.sin_addr.s_addr && c.sin_port == from.sin_port) return true;
      return false;
    };
    if (id == bn::kConnect) {
      if (!cfg_.multicast && !known()) clients_.push_back(from);
      std::uint8_t group[4] = {};
      ::inet_pton(AF_INET, cfg_.multicast_group.c_str(), group);
      const auto info = write_server_info_packet("teleop NatNet emulator", cfg_.version, cfg_.clock_hz,
                                                 cfg_.data_port, cfg_.multicast, group);
      (void)::sendto(fd_, info.data(), info.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
    } else if (id == bn::kDisconnect) {
      std::erase_if(clients_, [&](const sockaddr_in& c) {
        return c.sin_addr.s_addr == from.sin_addr.s_addr && c.sin_port == from.sin_port;
      });
    }
    // NAT_KEEPALIVE needs no answer; it keeps NAT/firewall state (and Motive's client list) alive.
  }
  while (!pending_.empty() && pending_.front().due <= now) {
    auto& p = pending_.front();
    p.frame.camera_data_received_ticks = p.frame.camera_mid_exposure_ticks;
    p.frame.transmit_ticks = ticks(now);
    const auto pkt = write_frame_packet(p.frame, cfg_.version);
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

}  // namespace teleop::sim::emulators
