// A UDP port the kernel says is free now, for a test's emulator to bind.
// Ports derived from the pid collided between test processes run in parallel (ctest -j):
// two formulas with overlapping ranges picked the same port about once in a few hundred runs.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <stdexcept>

namespace teleop::testing {

// Binds port 0 on 127.0.0.1, reads the kernel's choice and closes the socket. The kernel hands out
// ephemeral ports in turn, so the port is not reused by another bind(0) for a long while.
inline std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("free_udp_port: socket() failed");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error("free_udp_port: bind/getsockname failed");
  return ntohs(a.sin_port);
}

}  // namespace teleop::testing
