// libFuzzer target: the command lines of teleop_leader and teleop_follower, and the scenario
// overrides they (and teleop_sim) take as --set dotted.key=value.
// Byte 0 picks the mode:
//   0: leader command line, 1: follower command line. The rest, split at NUL or newline, is
//      argv[1..]; the CLI::App is built as leader/main.cpp and follower/main.cpp build it
//      (node::add_node_options, plus --plant and --shutdown-hold for the follower) and parses
//      it; a parse that succeeds then applies its --set values to a real scenario.
//   2: the rest, one override per line, applied to a real scenario (the --set path alone).
// Contract: CLI::ParseError (help, version and errors included) from parsing; ScenarioError
// naming the scenario file from the overrides; nothing else escapes.
// Not covered: run_node() itself (it opens DDS participants and devices), and the other
// tools' inline command lines (see docs/fuzz.md).
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "teleop/node/options.hpp"
#include "teleop/sim/scenario.hpp"

#ifndef TELEOP_FUZZ_SOURCE_DIR
#error "TELEOP_FUZZ_SOURCE_DIR (the source tree) is set by tests/fuzz/campaign/CMakeLists.txt"
#endif

namespace sim = teleop::sim;
using teleop::fuzz::finding;

namespace {

const std::string kScenario = TELEOP_FUZZ_SOURCE_DIR "/sim/scenarios/spatial_rtsbt.yaml";

const std::string& scenario_text() {
  static const std::string text = [] {
    std::ifstream in(kScenario);
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().empty()) finding("cannot read " + kScenario);
    return ss.str();
  }();
  return text;
}

void apply_overrides(const std::vector<std::string>& sets) {
  if (sets.empty()) return;
  (void)teleop::fuzz::expect_error<sim::ScenarioError>(
      kScenario, [&] { (void)sim::parse_scenario(scenario_text(), kScenario, sets); });
}

std::vector<std::string> split(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\0' || data[i] == '\n') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

}  // namespace

// Relative paths in the inputs (--config sim/scenarios/...) resolve against the source tree.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (chdir(TELEOP_FUZZ_SOURCE_DIR) != 0) finding("cannot chdir to the source tree");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int mode = data[0] % 3;
  std::vector<std::string> words = split(data + 1, size - 1);
  if (words.size() > 64) words.resize(64);
  if (mode == 2) {
    apply_overrides(words);
    return 0;
  }
  const bool leader = mode == 0;
  CLI::App app{"fuzz", leader ? "teleop_leader" : "teleop_follower"};
  teleop::node::NodeOptions o;
  o.role = leader ? teleop::transport::Role::leader : teleop::transport::Role::follower;
  teleop::node::add_node_options(app, o);
  if (!leader) {
    app.add_option("--plant", o.plant, "")->check(CLI::IsMember({"sim", "hardware"}))->capture_default_str();
    app.add_option("--shutdown-hold", o.shutdown_hold_s, "")->capture_default_str();
  }
  std::vector<const char*> argv{leader ? "teleop_leader" : "teleop_follower"};
  for (const auto& w : words) argv.push_back(w.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return 0;
  } catch (const std::exception& e) {
    finding(std::string("CLI parse: unexpected exception ") + typeid(e).name() + ": " + e.what());
  }
  apply_overrides(o.sets);
  return 0;
}
