// teleop_record: records every teleop topic of one or two DDS domains (each with its vendor)
// into MCAP, the samples' CDR bytes as received; or, with --export, turns a recording into CSV
// tables or a MATLAB .mat file. See docs/record.md ("The recorder").
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <set>

#include "export.hpp"
#include "recorder.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/qos.hpp"
#include "topics.hpp"

namespace rt = teleop::record_tool;
namespace tp = teleop::transport;

int main(int argc, char** argv) {
  CLI::App app{
      "teleop_record: records every teleop topic (state, announce, monitor, clock sync, ping) of one\n"
      "or more DDS domains into an MCAP file: each sample's CDR bytes exactly as received, schema\n"
      "encoding omgidl (idl/teleop.idl), log time = receive time (CLOCK_REALTIME), publish time =\n"
      "the writer's DDS source timestamp. SIGINT/SIGTERM close the file cleanly and print one JSON\n"
      "summary line on stdout (received, written, dropped, ...); after a SIGKILL every chunk flushed\n"
      "so far stays readable (--flush-s).\n"
      "With --export csv|mat FILE.mcap --out DIR: one CSV per topic, or DIR/FILE.mat with one struct\n"
      "of columns per topic.\n"};
  app.footer(
      "Examples:\n"
      "  teleop_record --dds fastdds --domain 0 --out runs/session.mcap\n"
      "  teleop_record --dds fastdds --domain 0 --dds2 cyclonedds --domain2 1 --out relay.mcap --duration 60\n"
      "  teleop_record --dds cyclonedds --domain 1 --out long.mcap --rotate-mb 100 --compression lz4\n"
      "  teleop_record --export csv runs/session.mcap --out runs/session_csv\n"
      "  teleop_record --export mat runs/session.mcap --out runs      (then in MATLAB: load('runs/session.mat'))\n"
      "Exit codes: 0 done (duration, SIGINT/SIGTERM or export finished), 1 write/read error (named),\n"
      "2 bad command line, 6 DDS failure.");
  std::vector<std::string> dds;
  std::vector<int> domains;
  std::string dds2;
  int domain2 = -1;
  rt::RecorderOptions o;
  std::string compression = "zstd", qos_file, export_fmt, input;
  double rotate_mb = 0, chunk_kb = 1024;
  app.add_option("--dds", dds,
                 "DDS vendor of a source, fastdds|cyclonedds (repeatable, paired with --domain; default fastdds)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--domain", domains,
                 "DDS domain of a source (repeatable, the n-th pairs with the n-th --dds; default 0)")
      ->check(CLI::Range(0, 230));
  app.add_option("--dds2", dds2, "vendor of a second source (the other side of teleop_delay)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--domain2", domain2, "domain of the second source")->check(CLI::Range(0, 230));
  app.add_option("--out", o.out, "recording: output FILE.mcap (default session.mcap); export: output DIR");
  app.add_option("--duration", o.duration_s, "stop after S seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--compression", compression, "chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  app.add_option("--rotate-mb", rotate_mb, "start a new file after N MB: FILE-0001.mcap, FILE-0002.mcap, ...")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rotate-s", o.rotate_s, "start a new file every N seconds (same naming)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--flush-s", o.flush_s,
                 "close the open chunk at least every S seconds: what a crash can lose (0: by size only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--chunk-kb", chunk_kb, "chunk size before compression (KiB)")
      ->check(CLI::Range(4.0, 1048576.0))
      ->capture_default_str();
  app.add_option("--topic", o.topics, "record only this DDS topic (repeatable; default: every teleop topic)");
  app.add_option("--qos", qos_file, "QoS profile YAML (as the nodes'); default: the built-in profile")
      ->check(CLI::ExistingFile);
  app.add_option("--export", export_fmt, "export FILE.mcap instead of recording: csv (one file per topic) or mat")
      ->check(CLI::IsMember({"csv", "mat"}));
  app.add_option("file", input, "the recording to export (with --export)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (!export_fmt.empty()) {
    if (input.empty()) {
      std::cerr << "teleop_record: --export needs the recording FILE.mcap\n";
      return 2;
    }
    if (app.count("--out") == 0) o.out = ".";
    int rc = 0;
    const std::string line =
        rt::export_recording(input, o.out, export_fmt == "csv" ? rt::ExportFormat::csv : rt::ExportFormat::mat, rc);
    std::cout << line << std::endl;
    if (rc != 0) std::cerr << "teleop_record: export failed (see \"error\")\n";
    return rc;
  }
  if (!input.empty()) {
    std::cerr << "teleop_record: a positional FILE is only for --export\n";
    return 2;
  }

  if (dds.empty()) dds.push_back("fastdds");
  if (domains.empty()) domains.assign(dds.size(), 0);
  if (domains.size() != dds.size()) {
    std::cerr << "teleop_record: give one --domain per --dds (" << dds.size() << " --dds, " << domains.size()
              << " --domain)\n";
    return 2;
  }
  for (std::size_t i = 0; i < dds.size(); ++i) o.sources.push_back({*tp::parse_vendor(dds[i]), domains[i]});
  if (!dds2.empty() || domain2 >= 0) {
    if (dds2.empty() || domain2 < 0) {
      std::cerr << "teleop_record: --dds2 and --domain2 go together\n";
      return 2;
    }
    o.sources.push_back({*tp::parse_vendor(dds2), domain2});
  }
  std::set<std::pair<int, int>> seen;
  for (const auto& s : o.sources) {
    if (!seen.insert({static_cast<int>(s.vendor), s.domain}).second) {
      std::cerr << "teleop_record: source " << tp::to_string(s.vendor) << " domain " << s.domain << " given twice\n";
      return 2;
    }
  }
  const auto known = rt::teleop_topics();
  for (const std::string& t : o.topics) {
    if (std::none_of(known.begin(), known.end(), [&](const rt::TopicSpec& k) { return k.dds_topic == t; })) {
      std::cerr << "teleop_record: --topic " << t << " is not a teleop topic; known:";
      for (const auto& k : known) std::cerr << " " << k.dds_topic;
      std::cerr << "\n";
      return 2;
    }
  }
  o.compression = compression == "zstd"  ? teleop::record::Compression::kZstd
                  : compression == "lz4" ? teleop::record::Compression::kLz4
                                         : teleop::record::Compression::kNone;
  o.rotate_bytes = static_cast<std::uint64_t>(rotate_mb * 1e6);
  o.chunk_bytes = static_cast<std::uint64_t>(chunk_kb * 1024);
  try {
    o.qos = qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(qos_file);
  } catch (const std::exception& e) {
    std::cerr << "teleop_record: " << e.what() << "\n";
    return 2;
  }

  teleop::runtime::install_shutdown_handlers();
  int rc = 0;
  try {
    const std::string line = rt::run_recorder(o, rc);
    std::cout << line << std::endl;
  } catch (const tp::TransportError& e) {
    std::cerr << "teleop_record: " << e.what() << "\n";
    return 6;
  } catch (const std::exception& e) {
    std::cerr << "teleop_record: " << e.what() << "\n";
    return 1;
  }
  return rc;
}
