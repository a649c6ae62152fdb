// teleop_dashboard's HTTP and WebSocket server (Boost.Beast, one thread): the page and its
// script, Debian's Chart.js from the system path, the decimated frames (GET /api/frames and the
// WebSocket /live), and the Foxglove WebSocket protocol on any WebSocket that asks for it.
#pragma once

#include "capture.hpp"
#include "command_link.hpp"
#include "live_view.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace teleop::dashboard {

struct ServerOptions {
  std::string bind{"127.0.0.1"};
  std::uint16_t port{8765};  // 0: any free port (the one taken is printed)
  std::string js_dir{"/usr/share/javascript/chart.js"};
  double frame_rate_hz{20.0};           // page frames a second
  double duration_s{0.0};               // 0: until SIGINT/SIGTERM
  std::size_t max_queued_frames{4096};  // per Foxglove client: beyond, messages are dropped (counted)
};

// Serves until the duration ends or a shutdown signal arrives. Throws on start-up failures
// (address in use, DDS refuses). `commands` (--allow-input) takes one client's publishes at a time.
void run_server(const ServerOptions& o, LiveCapture& capture, LiveView& view, CommandLink* commands = nullptr);

// true for 127.0.0.0/8, ::1 and ::ffff:127.x; false for any other address; nullopt when `bind`
// is not an address (the server says so when it tries).
[[nodiscard]] std::optional<bool> is_loopback(const std::string& bind);

}  // namespace teleop::dashboard
