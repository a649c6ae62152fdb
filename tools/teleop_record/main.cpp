// teleop_record: records every teleop topic of one or two DDS domains (each with its vendor)
// into MCAP, the samples' CDR bytes as received; or, with --export, turns a recording into CSV
// tables or a MATLAB .mat file. See docs/record.md ("The recorder").
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "export.hpp"
#include "recorder.hpp"
#include "source_options.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/qos.hpp"
#include "topics.hpp"

namespace rt = teleop::record_tool;
namespace tp = teleop::transport;

namespace {

// The command line as given (sources, recording options, export).
struct Args {
  rt::SourceArgs sources;
  rt::RecorderOptions o;
  std::string compression = "zstd", qos_file, export_fmt, input;
  double rotate_mb = 0, chunk_kb = 1024;
};

void add_options(CLI::App& app, Args& a) {
  app.footer(
      "Examples:\n"
      "  teleop_record --dds fastdds --domain 0 --out runs/session.mcap\n"
      "  teleop_record --dds fastdds --domain 0 --dds2 cyclonedds --domain2 1 --out relay.mcap --duration 60\n"
      "  teleop_record --dds cyclonedds --domain 1 --out long.mcap --rotate-mb 100 --compression lz4\n"
      "  teleop_record --export csv runs/session.mcap --out runs/session_csv\n"
      "  teleop_record --export mat runs/session.mcap --out runs      (then in MATLAB: load('runs/session.mat'))\n"
      "Exit codes: 0 done (duration, SIGINT/SIGTERM or export finished), 1 write/read error (named),\n"
      "2 bad command line, 6 DDS failure.");
  rt::add_source_options(app, a.sources, "the other side of teleop_delay");
  app.add_option("--out", a.o.out, "recording: output FILE.mcap (default session.mcap); export: output DIR");
  app.add_option("--duration", a.o.duration_s, "stop after S seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--compression", a.compression, "chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  app.add_option("--rotate-mb", a.rotate_mb, "start a new file after N MB: FILE-0001.mcap, FILE-0002.mcap, ...")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rotate-s", a.o.rotate_s, "start a new file every N seconds (same naming)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--flush-s", a.o.flush_s,
                 "close the open chunk at least every S seconds: what a crash can lose (0: by size only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--chunk-kb", a.chunk_kb, "chunk size before compression (KiB)")
      ->check(CLI::Range(4.0, 1048576.0))
      ->capture_default_str();
  app.add_option("--topic", a.o.topics, "record only this DDS topic (repeatable; default: every teleop topic)");
  app.add_option("--qos", a.qos_file, "QoS profile YAML (as the nodes'); default: the built-in profile")
      ->check(CLI::ExistingFile);
  app.add_option("--export", a.export_fmt, "export FILE.mcap instead of recording: csv (one file per topic) or mat")
      ->check(CLI::IsMember({"csv", "mat"}));
  app.add_option("file", a.input, "the recording to export (with --export)");
}

// Checks the sources and recording options and fills a.o; "" or why they are refused (exit 2).
std::string check_recording(Args& a) {
  if (std::string why = rt::resolve_sources(a.sources, a.o.sources); !why.empty()) return why;
  const auto known = rt::teleop_topics();
  for (const std::string& t : a.o.topics) {
    if (std::none_of(known.begin(), known.end(), [&](const rt::TopicSpec& k) { return k.dds_topic == t; })) {
      std::string why = "--topic " + t + " is not a teleop topic; known:";
      for (const auto& k : known) why += " " + k.dds_topic;
      return why;
    }
  }
  a.o.compression = a.compression == "zstd"  ? teleop::record::Compression::kZstd
                    : a.compression == "lz4" ? teleop::record::Compression::kLz4
                                             : teleop::record::Compression::kNone;
  a.o.rotate_bytes = static_cast<std::uint64_t>(a.rotate_mb * 1e6);
  a.o.chunk_bytes = static_cast<std::uint64_t>(a.chunk_kb * 1024);
  try {
    a.o.qos = a.qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(a.qos_file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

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
  Args a;
  add_options(app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (!a.export_fmt.empty()) {
    if (a.input.empty()) {
      std::cerr << "teleop_record: --export needs the recording FILE.mcap\n";
      return 2;
    }
    if (app.count("--out") == 0) a.o.out = ".";
    int rc = 0;
    const std::string line = rt::export_recording(
        a.input, a.o.out, a.export_fmt == "csv" ? rt::ExportFormat::csv : rt::ExportFormat::mat, rc);
    std::cout << line << std::endl;
    if (rc != 0) std::cerr << "teleop_record: export failed (see \"error\")\n";
    return rc;
  }
  if (!a.input.empty()) {
    std::cerr << "teleop_record: a positional FILE is only for --export\n";
    return 2;
  }

  if (const std::string why = check_recording(a); !why.empty()) {
    std::cerr << "teleop_record: " << why << "\n";
    return 2;
  }
  teleop::runtime::install_shutdown_handlers();
  int rc = 0;
  try {
    const std::string line = rt::run_recorder(a.o, rc);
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
