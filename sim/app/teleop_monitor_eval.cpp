// teleop_monitor_eval: the monitors' labelled evaluation (docs/monitor.md, "Evaluation").
// Runs every case of a suite file from its starts, unsupervised and supervised, in parallel,
// and prints one JSON line per run, the markdown tables and a final JSON line with the totals.
#include <atomic>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "teleop/sim/evaluation.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;

namespace {

struct Job {
  const sim::EvalCase* c;
  int start;
  bool supervised;
  sim::EvalRun run;
};

// Replaces the text between the two marker lines of a markdown file (the docs' table).
bool splice(const std::string& file, const std::string& body) {
  std::ifstream in(file);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const std::string b = "<!-- monitor-eval:begin -->\n", e = "<!-- monitor-eval:end -->";
  const auto i = s.find(b), j = s.find(e);
  if (i == std::string::npos || j == std::string::npos || j < i) return false;
  s = s.substr(0, i + b.size()) + body + s.substr(j);
  std::ofstream(file) << s;
  return true;
}

std::string default_label() {
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d", std::localtime(&now));
  return std::string(date) + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The monitors' labelled evaluation: runs a suite of nominal and failing scenarios (ground truth from the "
      "trajectory), unsupervised and supervised, and reports detection rate, lead time before divergence, false "
      "alarms per hour, checked fractions, and what supervision saves and costs."};
  std::string suite_file = TELEOP_EVAL_SUITE, out_dir, docs, label;
  std::vector<std::string> only;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool unsupervised_only = false;
  int max_starts = -1, only_start = -1;
  std::string runs_out;
  app.add_option("suite", suite_file, "suite file (YAML; docs/monitor.md, \"Evaluation\")")->capture_default_str();
  app.add_option("--case", only, "run only these cases (by name)");
  app.add_option("--max-starts", max_starts, "at most this many perturbed starts per case (-1: the suite's)");
  app.add_option("--start", only_start, "run only this start (0: the scenario's own, k: the k-th perturbed one)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--runs-out", runs_out,
                 "also write each run's teleop_sim outputs (log.csv, summary.json, plots) into "
                 "DIR/<case>-s<start>-<supervised|unsupervised>/");
  app.add_flag("--unsupervised-only", unsupervised_only, "skip the supervised runs");
  app.add_option("-j,--jobs", jobs, "runs in parallel")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--out", out_dir, "write runs.jsonl, totals.json and table.md into this directory");
  app.add_option("--docs", docs, "replace the table between <!-- monitor-eval:begin/end --> in this markdown file");
  app.add_option("--label", label, "date, machine and load for the table's caption (default: today, cores)");
  app.footer(
      "Examples:\n  teleop_monitor_eval -j 2 --out runs/monitor-eval\n"
      "  teleop_monitor_eval --case spatial --case delay_step_lambda12 --max-starts 1\n"
      "  teleop_monitor_eval --case gilbert_elliott --start 4 --runs-out runs/ge   # one run's log and plots");
  CLI11_PARSE(app, argc, argv);
  if (label.empty()) label = default_label();

  sim::EvalSuite suite;
  try {
    suite = sim::load_eval_suite(suite_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop_monitor_eval: %s\n", e.what());
    return 2;
  }
  if (!only.empty()) {
    std::vector<sim::EvalCase> keep;
    for (const auto& c : suite.cases)
      if (std::find(only.begin(), only.end(), c.name) != only.end()) keep.push_back(c);
    if (keep.size() != only.size()) {
      std::fprintf(stderr, "teleop_monitor_eval: %s: --case names a case the suite does not have\n",
                   suite_file.c_str());
      return 2;
    }
    suite.cases = keep;
  }
  std::vector<Job> work;
  if (only_start >= 0)
    for (const auto& c : suite.cases)
      if (only_start > c.starts) {
        std::fprintf(stderr, "teleop_monitor_eval: --start %d: case %s has starts 0..%d\n", only_start, c.name.c_str(),
                     c.starts);
        return 2;
      }
  for (const auto& c : suite.cases) {
    const int starts = max_starts >= 0 ? std::min(max_starts, c.starts) : c.starts;
    for (int k = 0; k <= starts; ++k)
      for (bool sup : {false, true})
        if (only_start < 0 || k == only_start)
          if (!sup || !unsupervised_only) work.push_back({&c, k, sup, {}});
  }
  std::atomic<std::size_t> next{0};
  std::mutex io;
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < work.size();) {
      Job& j = work[i];
      const std::string dir = runs_out.empty() ? std::string()
                                               : runs_out + "/" + j.c->name + "-s" + std::to_string(j.start) +
                                                     (j.supervised ? "-supervised" : "-unsupervised");
      j.run = sim::run_eval_case(suite, *j.c, j.start, j.supervised, dir);
      std::lock_guard<std::mutex> lk(io);
      std::printf("%s\n", sim::to_json(j.run).dump().c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  std::vector<sim::EvalRun> runs;
  for (auto& j : work) runs.push_back(j.run);
  const auto totals = sim::eval_totals(runs);
  const std::string table = sim::eval_markdown(suite, runs, totals, label);
  std::printf("\n%s\n", table.c_str());
  nlohmann::json final_line = sim::to_json(totals);
  final_line["label"] = label;
  std::printf("%s\n", final_line.dump().c_str());
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::ofstream jl(out_dir + "/runs.jsonl");
    for (const auto& r : runs) jl << sim::to_json(r).dump() << "\n";
    std::ofstream(out_dir + "/totals.json") << final_line.dump(2) << "\n";
    std::ofstream(out_dir + "/table.md") << table;
  }
  if (!docs.empty() && !splice(docs, table)) {
    std::fprintf(stderr, "teleop_monitor_eval: %s: no <!-- monitor-eval:begin --> ... end markers\n", docs.c_str());
    return 2;
  }
  return totals.errors ? 1 : 0;
}
