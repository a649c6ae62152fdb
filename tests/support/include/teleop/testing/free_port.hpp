// A UDP port that is free now, for a test's emulator to bind.
// Ports derived from the pid collided between test processes run in parallel (ctest -j): two
// formulas with overlapping ranges picked the same port about once in a few hundred runs. Then the
// kernel's choice (bind port 0) was used; but that port is in the ephemeral range, where any other
// socket bound to port 0 (a DDS participant's, another test's) could take it before the emulator
// bound it: seen once (2026-12-25, "natnet server: bind: Address already in use").
//
// Now: a random port between the DDS blocks of domains 20-99 (7400 + 250 d + 100..249: below the
// ephemeral range 32768-60999, and never a DDS port, which are 7400 + 250 d + 0..63), checked free
// on every address. Nothing on the machine hands these out, so only another test picking the same
// one of 12,000 at the same moment could take it.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <random>
#include <stdexcept>

namespace teleop::testing {

inline bool udp_port_is_free(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);  // as the emulators bind: free on every address
  a.sin_port = htons(port);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

inline std::uint16_t free_udp_port() {
  std::mt19937 rng(std::random_device{}());
  std::uniform_int_distribution<int> domain(20, 99), offset(100, 249);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const auto port = static_cast<std::uint16_t>(7400 + 250 * domain(rng) + offset(rng));
    if (udp_port_is_free(port)) return port;
  }
  throw std::runtime_error("free_udp_port: no free port between the DDS blocks after 200 tries");
}

}  // namespace teleop::testing
