// Benchmark: wake-up lateness of the 1 kHz absolute-deadline loop, with and without
// timer slack removed and with and without a CPU hog on the other core. Prints a
// table and one JSON line. Not a test: figures depend on the machine.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/runtime/realtime.hpp"

namespace {
struct Result {
  std::string name;
  double p50, p99, max;
  unsigned long long ticks, missed;
};

Result run(const std::string& name, double seconds, bool slack1, int fifo, bool load) {
  std::atomic<bool> stop{false};
  std::vector<std::thread> hogs;
  if (load) {
    hogs.emplace_back([&] {
      volatile double x = 0;
      while (!stop.load(std::memory_order_relaxed)) x = x + 1.0;
    });
  }
  Result r{name, 0, 0, 0, 0, 0};
  std::thread t([&] {
    teleop::runtime::RealtimeOptions o;
    o.timer_slack_1ns = slack1;
    o.fifo_priority = fifo;
    (void)teleop::runtime::apply_realtime(o);
    teleop::runtime::PeriodicLoop loop(1'000'000);
    loop.start();
    const auto n = static_cast<int>(seconds * 1000);
    for (int i = 0; i < n; ++i) (void)loop.wait_next();
    const auto& s = loop.stats();
    r = Result{name, s.percentile_us(0.5), s.percentile_us(0.99), s.max_us(), s.count(), s.missed()};
  });
  t.join();
  stop = true;
  for (auto& h : hogs) h.join();
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"1 kHz loop wake-up lateness: default slack vs 1 ns slack vs SCHED_FIFO, idle and loaded"};
  double seconds = 5.0;
  int fifo = 0;
  app.add_option("--seconds", seconds, "duration of each case")->check(CLI::PositiveNumber);
  app.add_option("--fifo", fifo, "also run a SCHED_FIFO case with this priority (needs CAP_SYS_NICE)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Result> rs;
  rs.push_back(run("default_slack", seconds, false, 0, false));
  rs.push_back(run("slack_1ns", seconds, true, 0, false));
  rs.push_back(run("slack_1ns_loaded", seconds, true, 0, true));
  if (fifo > 0) {
    rs.push_back(run("fifo", seconds, true, fifo, false));
    rs.push_back(run("fifo_loaded", seconds, true, fifo, true));
  }
  std::printf("%-18s %8s %8s %10s %8s %8s\n", "case", "p50_us", "p99_us", "max_us", "ticks", "missed");
  for (const auto& r : rs) {
    std::printf("%-18s %8.1f %8.1f %10.1f %8llu %8llu\n", r.name.c_str(), r.p50, r.p99, r.max, r.ticks, r.missed);
  }
  std::printf("{\"bench\":\"loop_jitter\",\"period_us\":1000,\"cases\":[");
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const auto& r = rs[i];
    std::printf(
        "%s{\"case\":\"%s\",\"p50_us\":%.1f,\"p99_us\":%.1f,\"max_us\":%.1f,\"ticks\":%llu,\"missed\":%llu,"
        "\"missed_pct\":%.4f}",
        i ? "," : "", r.name.c_str(), r.p50, r.p99, r.max, r.ticks, r.missed,
        r.ticks ? 100.0 * static_cast<double>(r.missed) / static_cast<double>(r.ticks + r.missed) : 0.0);
  }
  std::printf("]}\n");
  return 0;
}
