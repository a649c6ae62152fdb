// teleop_dashboard: a live view of a session. Subscribes to every teleop topic of one or two DDS
// domains and serves, on one port, a web page (tips, references, sync error, storage functions,
// modes, delays, loss, jitter) and the Foxglove WebSocket protocol. See docs/dashboard.md.
#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>

#include "capture.hpp"
#include "live_view.hpp"
#include "server.hpp"
#include "source_options.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/topics.hpp"

namespace db = teleop::dashboard;
namespace tp = teleop::transport;

int main(int argc, char** argv) {
  CLI::App app{
      "teleop_dashboard: a live view of a teleoperation session. Joins one or two DDS domains (the\n"
      "first is the leader's, the second the follower's, as teleop_delay joins them) and serves on\n"
      "http://BIND:PORT/ a page with both tips and their delayed references, sync error, V_1/V_2 and\n"
      "the ultimate bound, supervisor modes, one-way delays and loss per direction, and the senders'\n"
      "loop jitter, updated --rate times a second (Chart.js from Debian's libjs-chart.js). The same\n"
      "port speaks the Foxglove WebSocket protocol (foxglove.websocket.v1): Foxglove or Lichtblick\n"
      "open ws://BIND:PORT/ and get every teleop topic, CDR bytes as received, omgidl schemas.\n"
      "With --allow-input the page (and Foxglove's publish panels, clientPublish) can drag the target of\n"
      "teleop_leader --input browser on the first source's domain: hold the mouse button in a projection.\n"};
  app.footer(
      "Examples:\n"
      "  teleop_dashboard --dds fastdds --domain 0 --port 8765      (then open http://127.0.0.1:8765/)\n"
      "  teleop_dashboard --dds fastdds --domain 0 --dds2 cyclonedds --domain2 1 --port 8765\n"
      "  teleop_dashboard --dds cyclonedds --domain 0 --bind 0.0.0.0 --port 8765   (reachable from other hosts)\n"
      "  teleop_dashboard --dds fastdds --domain 0 --allow-input   (drive teleop_leader --input browser from the "
      "page)\n"
      "Endpoints: /  /dashboard.js  /input.js  /js/chart.min.js  /api/frames?since=N  /api/channels  ws /live\n"
      "Exit codes: 0 done (duration, SIGINT/SIGTERM), 1 cannot serve (address in use, ...), 2 bad\n"
      "command line (also --allow-input on a non-loopback --bind without --allow-remote-input), 6 DDS failure.");
  teleop::record_tool::SourceArgs source_args;
  std::string qos_file;
  int port = 8765;
  double history_s = 60;
  db::ServerOptions so;
  teleop::record_tool::add_source_options(app, source_args, "the follower's side of teleop_delay");
  app.add_option("--port", port, "TCP port (0: any free port, printed on stderr)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--bind", so.bind, "address to listen on (0.0.0.0: every interface)")->capture_default_str();
  app.add_option("--rate", so.frame_rate_hz, "page frames per second (the decimated streams)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  app.add_option("--history-s", history_s, "seconds of frames kept for a page that connects later")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  app.add_option("--js-dir", so.js_dir, "where Chart.js is (Debian libjs-chart.js)")->capture_default_str();
  app.add_option("--duration", so.duration_s, "stop after S seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  bool allow_input = false, allow_remote_input = false;
  app.add_flag("--allow-input", allow_input,
               "let the page (and Foxglove clients, clientPublish) drive teleop_leader --input browser on the first "
               "source's domain; refused unless --bind is a loopback address");
  app.add_flag("--allow-remote-input", allow_remote_input,
               "with --allow-input: accept a non-loopback --bind too (anyone who reaches the port can move the "
               "leader: there is no authentication)")
      ->needs("--allow-input");
  app.add_option("--qos", qos_file, "QoS profile YAML (as the nodes'); default: the built-in profile")
      ->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  std::vector<db::Source> sources;
  if (const std::string why = teleop::record_tool::resolve_sources(source_args, sources); !why.empty()) {
    std::cerr << "teleop_dashboard: " << why << "\n";
    return 2;
  }
  so.port = static_cast<std::uint16_t>(port);
  // Moving a robot arm from a page that has no login: only from this host unless said twice.
  if (allow_input && !allow_remote_input && db::is_loopback(so.bind) == false) {
    std::cerr << "teleop_dashboard: --allow-input on --bind " << so.bind
              << " refused: not a loopback address, so anyone who reaches the port could move the leader (no "
                 "authentication). Bind 127.0.0.1 (an SSH tunnel for another host), or add --allow-remote-input\n";
    return 2;
  }
  tp::QosProfile qos;
  try {
    qos = qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(qos_file);
  } catch (const std::exception& e) {
    std::cerr << "teleop_dashboard: " << e.what() << "\n";
    return 2;
  }

  teleop::runtime::install_shutdown_handlers();
  try {
    db::LiveCapture capture(sources, qos);
    db::LiveView view(capture, static_cast<std::size_t>(history_s * so.frame_rate_hz));
    std::optional<db::CommandLink> commands;
    if (allow_input) {
      commands.emplace(sources.front(), qos.at_or_builtin(tp::kQosCommand));
      std::cerr << "teleop_dashboard: input allowed: commands go to " << tp::topics::kOperatorCommand << " on "
                << tp::to_string(sources.front().vendor) << " domain " << sources.front().domain << "\n";
    }
    db::run_server(so, capture, view, commands ? &*commands : nullptr);
  } catch (const tp::TransportError& e) {
    std::cerr << "teleop_dashboard: " << e.what() << "\n";
    return 6;
  } catch (const std::exception& e) {
    std::cerr << "teleop_dashboard: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "teleop_dashboard: stopped\n";
  return 0;
}
