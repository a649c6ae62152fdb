// teleop_replay: publishes a teleop_record recording back onto DDS with its recorded timing,
// e.g. a recorded leader session driving a live follower. See docs/record.md ("Replay").
#include <CLI/CLI.hpp>

#include <iostream>

#include "commands.hpp"
#include "replay.hpp"
#include "teleop/runtime/shutdown.hpp"

namespace rp = teleop::replay;
namespace tp = teleop::transport;

int main(int argc, char** argv) {
  CLI::App app{
      "teleop_replay: publishes a recording made by teleop_record (MCAP) back onto DDS, each message at\n"
      "its recorded instant (log time) scaled by --rate, through the same typed writers and QoS as the\n"
      "nodes. By default the samples' own stamps (stamp_ns, clock fields) are moved onto this machine's\n"
      "clock by the same map, so a live node takes the stream as fresh; sequence numbers continue across\n"
      "--loop passes. Commands on stdin, one per line: p (pause/resume), s [N] (step N messages), q (quit).\n"
      "Ends with one JSON summary line on stdout (published per topic, lateness against the schedule).\n"};
  app.footer(
      "Examples:\n"
      "  teleop_replay runs/try/session.mcap --side leader --dds fastdds --domain 0\n"
      "      (a recorded leader drives a live follower: start teleop_follower first, same domain)\n"
      "  teleop_replay relay.mcap --from-domain 1 --side follower --dds cyclonedds --domain 1\n"
      "  teleop_replay session.mcap --topic rt/teleop/leader/state --rate 0.5 --loop 3 --start 10 --end 20\n"
      "  teleop_replay session.mcap --paused          (then type s, s 100, p, q)\n"
      "Exit codes: 0 done, 1 the recording is unreadable or damaged (named), 2 bad command line or\n"
      "nothing to replay, 6 DDS failure.");
  rp::ReplayOptions o;
  std::string dds = "fastdds", qos_file;
  int from_domain = -1;
  bool loop_forever = false, no_restamp = false;
  app.add_option("file", o.file, "the recording (FILE.mcap)")->required()->check(CLI::ExistingFile);
  app.add_option("--dds", dds, "DDS vendor to publish with")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain to publish on")->check(CLI::Range(0, 230))->capture_default_str();
  app.add_option("--rate", o.rate, "speed: 2 plays twice as fast (stamps scale too; a live node needs 1)")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--loop", o.loops, "passes over the window (0: until stopped)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--loop-forever", loop_forever, "same as --loop 0");
  app.add_option("--topic,--topics", o.topics, "publish only this DDS topic (or MCAP channel topic); repeatable");
  app.add_option("--side", o.side, "publish only what this side published (state, announce, monitor, its clock half)")
      ->check(CLI::IsMember({"leader", "follower"}));
  app.add_option("--from-domain", from_domain,
                 "take the channels recorded from this DDS domain (a relay recording has two)")
      ->check(CLI::Range(0, 230));
  app.add_option("--start", o.start_s, "start this many seconds after the recording's first message")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--end", o.end_s, "stop this many seconds after the recording's first message (0: its end)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--paused", o.paused, "start paused; step with 's [N]', resume with 'p' on stdin");
  app.add_flag("--no-restamp", no_restamp, "publish the recorded stamps unchanged (a live node rejects them as stale)");
  app.add_option("--wait-match", o.wait_match_s, "wait up to S s for a reader of every topic before the first message")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--qos", qos_file, "QoS profile YAML (as the nodes'); default: the built-in profile")
      ->check(CLI::ExistingFile);
  app.add_flag("-q,--quiet", o.quiet, "no progress lines on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (loop_forever) o.loops = 0;
  o.restamp = !no_restamp;
  o.vendor = *tp::parse_vendor(dds);
  if (from_domain >= 0) o.from_domain = from_domain;
  if (o.end_s > 0 && o.end_s <= o.start_s) {
    std::cerr << "teleop_replay: --end must be after --start\n";
    return 2;
  }
  try {
    o.qos = qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(qos_file);
  } catch (const std::exception& e) {
    std::cerr << "teleop_replay: " << e.what() << "\n";
    return 2;
  }

  teleop::record::McapReader reader;
  if (auto st = reader.open(o.file); !st.ok) {
    std::cerr << "teleop_replay: " << o.file << ": " << st.error << "\n";
    return 1;
  }
  if (!reader.report().used_summary && !o.quiet)
    std::cerr << "teleop_replay: " << o.file << " has no usable summary (" << reader.report().summary_problem
              << "); replaying what a scan of it recovers\n";
  rp::Plan plan;
  if (const std::string why = rp::make_plan(reader, o, plan); !why.empty()) {
    std::cerr << "teleop_replay: " << why << "\n";
    return 2;
  }
  if (!o.quiet) {
    for (const auto& c : plan.channels)
      std::cerr << "teleop_replay: " << c.mcap_topic << " -> " << c.dds_topic << " (" << c.recorded << " recorded)\n";
  }

  teleop::runtime::install_shutdown_handlers();
  rp::Controls controls;
  int rc = 0;
  try {
    rp::CommandReader commands(controls);
    const std::string line = rp::run_replay(reader, plan, o, controls, rc);
    std::cout << line << std::endl;
  } catch (const tp::TransportError& e) {
    std::cerr << "teleop_replay: " << e.what() << "\n";
    return 6;
  }
  return rc;
}
