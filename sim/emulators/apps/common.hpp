// Shared bits of the emulator executables: version strings, absolute-deadline pacing, signals.
#pragma once

#include <csignal>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <string>

#include "teleop/bridge/natnet_types.hpp"

namespace teleop::sim::emulators::app {

inline volatile std::sig_atomic_t g_stop = 0;
inline void on_signal(int) { g_stop = 1; }
inline void install_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

inline bridge::natnet::Version parse_version(const std::string& s) {
  unsigned a = 0, b = 0;
  if (std::sscanf(s.c_str(), "%u.%u", &a, &b) < 1 || a > 255 || b > 255)
    throw std::runtime_error("--natnet-version: expected MAJOR.MINOR, got '" + s + "'");
  return {static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b), 0, 0};
}

// Sleeps to an absolute deadline so one late tick does not shift every later one.
inline void sleep_until(timespec& next, long period_ns) {
  next.tv_nsec += period_ns;
  while (next.tv_nsec >= 1000000000L) {
    next.tv_nsec -= 1000000000L;
    ++next.tv_sec;
  }
  ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
}

}  // namespace teleop::sim::emulators::app
