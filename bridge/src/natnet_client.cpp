#include "teleop/bridge/natnet_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace teleop::bridge {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("natnet: " + what + ": " + std::strerror(errno));
}

in_addr parse_ipv4(const std::string& s, const char* field) {
  in_addr a{};
  if (::inet_pton(AF_INET, s.c_str(), &a) != 1) {
    throw std::runtime_error(std::string("natnet: ") + field + " is not an IPv4 address: '" + s + "'");
  }
  return a;
}

}  // namespace

NatNetClient::NatNetClient(NatNetConfig cfg) : cfg_(std::move(cfg)) {}

NatNetClient::~NatNetClient() { close(); }

void NatNetClient::close() noexcept {
  if (command_fd_ >= 0) {
    if (!cfg_.multicast && server_info_) send_command(natnet::kDisconnect, nullptr, 0);
    ::close(command_fd_);
  }
  if (data_fd_ >= 0) ::close(data_fd_);
  command_fd_ = data_fd_ = -1;
}

void NatNetClient::open() {
  close();
  natnet::require_supported(cfg_.assumed_version, "natnet: assumed_version", true);
  natnet::require_supported(cfg_.requested_version, "natnet: requested_version", true);
  if (cfg_.multicast && cfg_.requested_version.major != 0)
    throw std::invalid_argument(
        "natnet: requested_version: Motive switches the stream version for unicast "
        "clients only (multicast listeners share one stream)");
  stream_ = cfg_.assumed_version;
  bitstream_ = BitstreamState::kNotRequested;
  server_info_.reset();
  const in_addr local = parse_ipv4(cfg_.local_address, "local_address");
  (void)parse_ipv4(cfg_.server_address, "server_address");
  command_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (command_fd_ < 0) fail("socket(command)");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr = local;
  a.sin_port = 0;  // the server replies (and, unicast, streams) to wherever we sent from
  if (::bind(command_fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) fail("bind(command)");
  const int rcvbuf = 1 << 20;
  ::setsockopt(command_fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));

  if (cfg_.multicast) {
    const in_addr group = parse_ipv4(cfg_.multicast_group, "multicast_group");
    data_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (data_fd_ < 0) fail("socket(data)");
    const int one = 1;
    if (::setsockopt(data_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) fail("SO_REUSEADDR");
    ::setsockopt(data_fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
    sockaddr_in d{};
    d.sin_family = AF_INET;
    d.sin_addr.s_addr = htonl(INADDR_ANY);
    d.sin_port = htons(cfg_.data_port);
    if (::bind(data_fd_, reinterpret_cast<sockaddr*>(&d), sizeof(d)) != 0) fail("bind(data port)");
    ip_mreq m{};
    m.imr_multiaddr = group;
    m.imr_interface = local;
    if (::setsockopt(data_fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof(m)) != 0) fail("IP_ADD_MEMBERSHIP");
  }
  sent_connect_ = false;
}

void NatNetClient::send_command(std::uint16_t id, const void* payload, std::uint16_t bytes) noexcept {
  std::uint8_t pkt[natnet::kHeaderBytes + 300];
  if (bytes > sizeof(pkt) - natnet::kHeaderBytes) return;
  std::memcpy(pkt, &id, 2);
  std::memcpy(pkt + 2, &bytes, 2);
  if (bytes) std::memcpy(pkt + natnet::kHeaderBytes, payload, bytes);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(cfg_.command_port);
  ::inet_pton(AF_INET, cfg_.server_address.c_str(), &to.sin_addr);
  (void)::sendto(command_fd_, pkt, natnet::kHeaderBytes + bytes, 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
}

void NatNetClient::on_server_info(const natnet::ServerInfo& info) noexcept {
  const bool first = !server_info_;
  server_info_ = info;
  if (!first) return;  // a repeated SERVERINFO (our connect retries) must not undo a switch
  if (stats_.rehandshakes > 0 && !info.natnet.same_layout(before_rehandshake_)) ++stats_.version_changes;
  stream_ = info.natnet;
  const natnet::Version want = cfg_.requested_version;
  if (want.major == 0 || want.same_layout(stream_)) return;
  // Asked even of a server announcing 3.x: it may be a 4.x server another client switched
  // down. A Motive 2.x server answers NAT_UNRECOGNIZED_REQUEST, which is a refusal.
  bitstream_ = BitstreamState::kPending;
}

void NatNetClient::on_response(const natnet::PacketView& pv) noexcept {
  if (bitstream_ != BitstreamState::kPending) return;
  natnet::Response r;
  if (pv.message_id == natnet::kUnrecognizedRequest) {
    bitstream_ = BitstreamState::kRefused;
    stats_.bitstream_response = -1;
  } else if (natnet::parse_response(pv.payload, r) == natnet::ParseError::kOk && r.has_code) {
    stats_.bitstream_response = r.code;
    bitstream_ = r.code == 0 ? BitstreamState::kAccepted : BitstreamState::kRefused;
    // Frames sent after Motive's answer are in the new layout.
    if (r.code == 0) stream_ = cfg_.requested_version;
  }
}

bool NatNetClient::handle(const std::uint8_t* data, std::size_t n, Clock::time_point now, StampedFrame& out) noexcept {
  ++stats_.packets;
  natnet::PacketView pv;
  natnet::ParseError e = natnet::parse_packet({data, n}, pv);
  if (e != natnet::ParseError::kOk) {
    ++stats_.parse_errors;
    stats_.last_error = e;
    return false;
  }
  if (pv.message_id == natnet::kResponse || pv.message_id == natnet::kUnrecognizedRequest) {
    on_response(pv);
    return false;
  }
  if (pv.message_id == natnet::kModelDef) {
    ++stats_.model_definitions_ignored;
    return false;
  }
  if (pv.message_id == natnet::kServerInfo) {
    natnet::ServerInfo info;
    e = natnet::parse_server_info(pv.payload, info);
    if (e == natnet::ParseError::kOk) {
      on_server_info(info);
    } else {
      ++stats_.parse_errors;
      stats_.last_error = e;
    }
    return false;
  }
  if (pv.message_id != natnet::kFrameOfData) return false;
  if (stream_.major == 0) {
    ++stats_.frames_before_server_info;
    return false;
  }
  e = natnet::parse_frame(pv.payload, stream_, scratch_);
  if (e != natnet::ParseError::kOk) {
    ++stats_.parse_errors;
    stats_.last_error = e;
    // UDP delivers datagrams whole, so frames that keep failing are in another layout: ask
    // the server again what it streams (NAT_CONNECT -> SERVERINFO), as a client does at start.
    if (++frame_errors_in_row_ >= kRehandshakeAfter && server_info_) {
      before_rehandshake_ = stream_;
      server_info_.reset();
      sent_connect_ = false;
      frame_errors_in_row_ = 0;
      ++stats_.rehandshakes;
    }
    return false;
  }
  frame_errors_in_row_ = 0;
  out.frame = scratch_;
  ++stats_.frames;
  if (have_frame_ && out.frame.frame_number != last_frame_number_ + 1) ++stats_.frame_gaps;
  have_frame_ = true;
  last_frame_number_ = out.frame.frame_number;
  out.received = now;
  out.exposure_valid = false;
  if (server_info_ && server_info_->clock_frequency_hz > 0) {
    const double hz = static_cast<double>(server_info_->clock_frequency_hz);
    const double host_rx = to_seconds(now);
    offset_.add(host_rx, static_cast<double>(out.frame.transmit_ticks) / hz);
    out.exposure_host_s = offset_.to_host(static_cast<double>(out.frame.camera_mid_exposure_ticks) / hz);
    out.latency_s = host_rx - out.exposure_host_s;
    out.exposure_valid = true;
  }
  return true;
}

void NatNetClient::send_bitstream_request() noexcept {
  char cmd[32];  // "Bitstream,255.255" at most, NUL-terminated as Motive reads it
  const int n = std::snprintf(cmd, sizeof(cmd), "Bitstream,%u.%u", unsigned{cfg_.requested_version.major},
                              unsigned{cfg_.requested_version.minor});
  send_command(natnet::kRequest, cmd, static_cast<std::uint16_t>(n + 1));
}

void NatNetClient::send_due(Clock::time_point now) noexcept {
  if (!server_info_ && (!sent_connect_ || now - last_connect_ >= cfg_.connect_retry)) {
    // Motive answers NAT_CONNECT with SERVERINFO; the sender block names us and our version.
    std::uint8_t sender[264] = {};
    std::memcpy(sender, "teleop", 6);
    sender[260] = 4;
    sender[261] = 1;
    send_command(natnet::kConnect, sender, sizeof(sender));
    sent_connect_ = true;
    last_connect_ = now;
    return;
  }
  if (bitstream_ == BitstreamState::kPending && now - last_bitstream_ >= cfg_.connect_retry) {
    send_bitstream_request();  // repeated until answered: UDP may lose either datagram
    last_bitstream_ = now;
  }
  if (!cfg_.multicast && server_info_ && now - last_keepalive_ >= cfg_.keepalive_interval) {
    send_command(natnet::kKeepAlive, nullptr, 0);
    last_keepalive_ = now;
  }
}

bool NatNetClient::poll(StampedFrame& out, std::chrono::milliseconds wait) { return poll_once(out, wait, false); }

// `startup`: MODELDEF is parsed (allocates) instead of ignored.
bool NatNetClient::poll_once(StampedFrame& out, std::chrono::milliseconds wait, bool startup) {
  if (command_fd_ < 0) return false;
  send_due(Clock::now());
  pollfd fds[2] = {{command_fd_, POLLIN, 0}, {data_fd_, POLLIN, 0}};
  const nfds_t nfds = data_fd_ >= 0 ? 2 : 1;
  if (::poll(fds, nfds, static_cast<int>(wait.count())) <= 0) return false;
  bool got = false;
  for (nfds_t i = 0; i < nfds; ++i) {
    for (int k = 0; k < 256; ++k) {  // drain, keep the newest frame
      const ssize_t n = ::recv(fds[i].fd, buf_, sizeof(buf_), 0);
      if (n <= 0) break;
      natnet::PacketView pv;
      if (startup && natnet::parse_packet({buf_, static_cast<std::size_t>(n)}, pv) == natnet::ParseError::kOk &&
          pv.message_id == natnet::kModelDef && stream_.major != 0) {
        model_defs_error_ = natnet::parse_model_definitions(pv.payload, stream_, model_defs_);
        have_model_defs_ = true;
        continue;
      }
      got |= handle(buf_, static_cast<std::size_t>(n), Clock::now(), out);
    }
  }
  return got;
}

void NatNetClient::connect(Clock::time_point deadline, bool want_model_definitions) {
  if (command_fd_ < 0) open();
  auto wait_for = [&](auto done, const std::string& what) {
    const auto scratch = std::make_unique<StampedFrame>();  // start-up: the heap is fine here
    while (!done()) {
      if (Clock::now() >= deadline) throw std::runtime_error("natnet: " + what);
      (void)poll_once(*scratch, std::chrono::milliseconds(5), true);
    }
  };
  wait_for([&] { return server_info_.has_value(); }, "no SERVERINFO from " + cfg_.server_address + ":" +
                                                         std::to_string(cfg_.command_port) + " (is Motive streaming?)");
  wait_for([&] { return bitstream_ != BitstreamState::kPending; },
           "no answer to Bitstream," + natnet::to_text(cfg_.requested_version));
  if (bitstream_ == BitstreamState::kRefused)
    throw std::runtime_error("natnet: requested_version: the server (NatNet " + natnet::to_text(server_info_->natnet) +
                             ") refused Bitstream," + natnet::to_text(cfg_.requested_version) +
                             (stats_.bitstream_response >= 0
                                  ? " (response code " + std::to_string(stats_.bitstream_response) + ")"
                                  : std::string(" (unrecognized request: only a 4.x server switches versions)")));
  if (!natnet::is_supported(stream_))
    throw std::runtime_error("natnet: the server streams NatNet " + natnet::to_text(stream_) +
                             ", which is not supported (supported: " + natnet::kSupportedVersionsText +
                             "; set requested_version to have a 4.x server switch)");
  if (!want_model_definitions) return;
  have_model_defs_ = false;
  auto last_request = Clock::time_point{};
  wait_for(
      [&] {
        if (have_model_defs_) return true;
        if (Clock::now() - last_request >= cfg_.connect_retry) {
          send_command(natnet::kRequestModelDef, nullptr, 0);
          last_request = Clock::now();
        }
        return false;
      },
      "no MODELDEF answer to NAT_REQUEST_MODELDEF");
  if (model_defs_error_ != natnet::ParseError::kOk)
    throw std::runtime_error(std::string("natnet: malformed MODELDEF (NatNet ") + natnet::to_text(stream_) +
                             "): " + natnet::to_string(model_defs_error_));
}

}  // namespace teleop::bridge
