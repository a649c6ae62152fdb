// Benchmark: how often the guest itself does not run. One SCHED_FIFO thread per CPU spins on
// CLOCK_MONOTONIC and counts the gaps between consecutive reads: with nothing else to run, a
// gap is time the hypervisor took the vCPU away. No loop on this machine can do better than
// these gaps, so they bound what the node jitter figures can show. Prints a table and one JSON line.
#include <CLI/CLI.hpp>

#include <pthread.h>
#include <sched.h>

#include <cstdio>
#include <ctime>
#include <thread>
#include <vector>

namespace {
long long now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

struct Gaps {
  int cpu = 0;
  long long over_100us = 0, over_1ms = 0, over_10ms = 0, max_ns = 0, lost_ns = 0;
  bool fifo = false;
};

void spin(Gaps& g, double seconds, int fifo) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(g.cpu, &set);
  (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  sched_param p{};
  p.sched_priority = fifo;
  g.fifo = fifo > 0 && pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  const long long end = now_ns() + static_cast<long long>(seconds * 1e9);
  long long prev = now_ns();
  while (prev < end) {
    const long long n = now_ns();
    const long long gap = n - prev;
    if (gap > 100000) {
      ++g.over_100us;
      g.lost_ns += gap;
    }
    if (gap > 1000000) ++g.over_1ms;
    if (gap > 10000000) ++g.over_10ms;
    if (gap > g.max_ns) g.max_ns = gap;
    prev = n;
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Host stalls: per CPU, a SCHED_FIFO spinner counts the gaps in which the guest did not run "
      "(hypervisor preemption). Run on an otherwise idle machine."};
  double seconds = 10.0;
  int fifo = 90;
  app.add_option("--seconds", seconds, "how long to spin")->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  app.add_option("--fifo", fifo, "SCHED_FIFO priority of the spinners (0: normal)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const unsigned ncpu = std::max(1u, std::thread::hardware_concurrency());
  std::vector<Gaps> g(ncpu);
  std::vector<std::thread> t;
  for (unsigned c = 0; c < ncpu; ++c) {
    g[c].cpu = static_cast<int>(c);
    t.emplace_back(spin, std::ref(g[c]), seconds, fifo);
  }
  for (auto& th : t) th.join();
  std::printf("%-5s %6s %12s %10s %10s %12s %14s\n", "cpu", "fifo", "gaps>100us", "gaps>1ms", "gaps>10ms", "max [ms]",
              "lost [%]");
  std::string json = "{\"bench\":\"host_stalls\",\"seconds\":" + std::to_string(seconds) + ",\"cpus\":[";
  for (const Gaps& x : g) {
    const double lost = 100.0 * static_cast<double>(x.lost_ns) / (seconds * 1e9);
    std::printf("%-5d %6s %12lld %10lld %10lld %12.3f %14.3f\n", x.cpu, x.fifo ? "yes" : "no", x.over_100us, x.over_1ms,
                x.over_10ms, static_cast<double>(x.max_ns) * 1e-6, lost);
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s{\"cpu\":%d,\"fifo\":%s,\"gaps_over_100us\":%lld,\"gaps_over_1ms\":%lld,\"gaps_over_10ms\":%lld,"
                  "\"max_ms\":%.3f,\"lost_percent\":%.4f}",
                  x.cpu == 0 ? "" : ",", x.cpu, x.fifo ? "true" : "false", x.over_100us, x.over_1ms, x.over_10ms,
                  static_cast<double>(x.max_ns) * 1e-6, lost);
    json += buf;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
