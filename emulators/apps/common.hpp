// Shared bits of the emulator executables: version strings, absolute-deadline pacing, signals.
#pragma once

#include <csignal>
#include <cstdio>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>

#include "teleop/bridge/natnet_version.hpp"

namespace teleop::emulators::app {

inline volatile std::sig_atomic_t g_stop = 0;
inline void on_signal(int) { g_stop = 1; }
inline void install_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

// --natnet-version: one of the supported versions, else the reason on stderr and exit code 2
// (a usage error; the emulator must not stream a layout Motive never sends).
inline constexpr int kUsageExit = 2;
inline std::optional<bridge::natnet::Version> natnet_version_arg(const char* program, const std::string& s) {
  try {
    return bridge::natnet::parse_supported_version(s, "--natnet-version");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return std::nullopt;
  }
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

}  // namespace teleop::emulators::app
