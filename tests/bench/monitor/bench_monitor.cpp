// Cost of the monitors per 1 kHz tick, to compare with a control step: the node's
// NodeMonitor (local terms + assembly + dissipation/bound/precondition checks), the
// supervisor, the lambda scheduler, one passivity port and the playout buffer.
// Prints figures and one JSON line.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "teleop/delay/playout_buffer.hpp"
#include "teleop/monitor/lambda_scheduler.hpp"
#include "teleop/monitor/node_monitor.hpp"
#include "teleop/monitor/passivity_observer.hpp"
#include "teleop/monitor/supervisor.hpp"

using namespace teleop;
using Clock = std::chrono::steady_clock;

namespace {
struct Stats {
  double mean_ns, p50_ns, p99_ns, p999_ns, max_ns;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  return {s / v.size(), v[v.size() / 2], v[static_cast<std::size_t>(0.99 * (v.size() - 1))],
          v[static_cast<std::size_t>(0.999 * (v.size() - 1))], v.back()};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Monitor cost per tick (NodeMonitor + supervisor + lambda scheduler + passivity port + playout)"};
  int ticks = 200000;
  int dof = 4;
  int task = 3;
  app.add_option("--ticks", ticks, "ticks to time")->check(CLI::PositiveNumber);
  app.add_option("--dof", dof, "configuration dimension (4: spatial 4.5 follower)")
      ->check(CLI::Range(1, model::kMaxDof));
  app.add_option("--task", task, "task dimension")->check(CLI::Range(1, model::kMaxTask));
  CLI11_PARSE(app, argc, argv);

  monitor::NodeMonitorConfig nc;
  nc.side = monitor::Side::kLeader;
  nc.params.lambda = 1.4;
  nc.params.tbar_s = 0.4;
  nc.params.tbar_r = 0.3;
  nc.params.xi = 0.01;
  monitor::NodeMonitor node(nc);
  monitor::Supervisor sup(monitor::SupervisorConfig{});
  monitor::LambdaScheduler lam(monitor::LambdaSchedulerConfig{});
  monitor::PassivityPort port;
  delay::PlayoutConfig pc;
  pc.delay_s = 0.4;
  delay::PlayoutBuffer<model::VecX> playout(pc);

  model::VecQ s = model::VecQ::Constant(dof, 0.1);
  model::MatQ m = model::MatQ::Identity(dof, dof), d = model::MatQ::Identity(dof, dof) * 2.5;
  model::VecX e(task), x(task), v(task), f(task), f_out(task), played(task);
  monitor::LocalTerms peer;
  std::vector<double> cost(static_cast<std::size_t>(ticks));
  double sink = 0;
  for (int k = 0; k < ticks + 1000; ++k) {
    const double t = k * 1e-3;
    const auto tn = static_cast<std::int64_t>(k) * 1'000'000;
    for (int i = 0; i < task; ++i) {
      x(i) = std::sin(t + i);
      v(i) = std::cos(t + i);
      e(i) = 0.01 * std::sin(3 * t + i);
      f(i) = -v(i);
    }
    s(0) = 0.1 * std::sin(t);
    const auto t0 = Clock::now();
    const monitor::LocalTerms& lt = node.local_step(t, x, monitor::SideSignals{s, m, d, e, e, v, x, e, 0.0});
    (void)playout.push(tn, tn + 400'000'000, x);
    (void)playout.output(tn, played);
    node.on_peer_delay(0.39, 1e-4, false);
    (void)node.on_peer_sample(t - 0.4, x, lt);
    const auto& ls = lam.step(1e-3, 0.7);
    const auto pr = port.step(1e-3, f, v, 1e9, f_out);
    const auto& so = sup.step(t, 1e-3, node.supervisor_inputs(true, true));
    const auto t1 = Clock::now();
    sink += ls.lambda + pr.alpha + so.ramp + played(0);
    if (k >= 1000) cost[static_cast<std::size_t>(k - 1000)] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  const Stats st = stats(cost);
  std::printf(
      "monitor tick (dof %d, task %d, %d ticks): mean %.0f ns, p50 %.0f ns, p99 %.0f ns, p99.9 %.0f ns, max %.0f ns\n",
      dof, task, ticks, st.mean_ns, st.p50_ns, st.p99_ns, st.p999_ns, st.max_ns);
  std::printf("share of a 1 ms tick at p99: %.3f %%\n", st.p99_ns / 1e6 * 100.0);
  std::printf(
      "{\"bench\":\"monitor_tick\",\"dof\":%d,\"task\":%d,\"ticks\":%d,\"mean_ns\":%.0f,\"p50_ns\":%.0f,"
      "\"p99_ns\":%.0f,\"p999_ns\":%.0f,\"max_ns\":%.0f,\"sink\":%.3g}\n",
      dof, task, ticks, st.mean_ns, st.p50_ns, st.p99_ns, st.p999_ns, st.max_ns, sink);
  return 0;
}
