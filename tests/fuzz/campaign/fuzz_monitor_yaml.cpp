// libFuzzer target: the monitor/supervisor section (a scenario's or a node config's monitor:)
// through monitor::parse_monitor_settings, then the checks built from it as the nodes and the
// simulator build them (dissipation ring, chatter, frozen, lambda scheduler, passivity port,
// supervisor). Contract: settings, or std::runtime_error naming the file and field (never a
// yaml-cpp exception); settings that load have finite numbers and build their checks without
// an allocation beyond the memory limit.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "teleop/monitor/config_yaml.hpp"

namespace mon = teleop::monitor;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

namespace {
void finite(double v, const char* f) {
  if (!std::isfinite(v)) finding(std::string("monitor.") + f + ": non-finite value accepted");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = "monitor.yaml";
  YAML::Node root;
  try {
    root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: the callers report that themselves
  }
  // A whole scenario-like document with a monitor: key, or the section itself. The simulator's
  // own keys (supervise, peer_timeout_s/_ms) are taken out first, as sim/src/monitor_wiring.cpp
  // does before it hands the rest to this loader.
  YAML::Node section = root.IsMap() && root["monitor"] ? YAML::Node(root["monitor"]) : root;
  if (section.IsMap()) {
    section = YAML::Clone(section);
    for (const char* k : {"supervise", "peer_timeout_s", "peer_timeout_ms"})
      if (section[k]) section.remove(k);
  }
  mon::MonitorSettings m;
  if (!teleop::fuzz::expect_error<std::runtime_error>(
          file, [&] { m = mon::parse_monitor_settings(section, file, "monitor"); }))
    return 0;
  finite(m.dissipation.window_s, "dissipation.window_s");
  finite(m.dissipation.period_s, "dissipation.period_s");
  finite(m.dissipation.max_gap_s, "dissipation.max_gap_s");
  finite(m.bound.transient_s, "bound.transient_s");
  finite(m.bound.dwell_s, "bound.dwell_s");
  finite(m.bound.margin, "bound.margin");
  finite(m.frozen.frozen_s, "frozen.frozen_s");
  finite(m.lambda_scheduler.margin, "lambda_scheduler.margin");
  finite(m.supervisor.ramp_up_s, "supervisor.ramp_up_s");
  finite(m.supervisor.recover_clear_s, "supervisor.recover_clear_s");
  // What the monitors are built from (NodeMonitor, the simulator's monitor wiring).
  mon::DissipationCheck dissipation(m.dissipation);
  (void)dissipation.push(0.0, 1.0, 0.0, 0.0);
  (void)dissipation.push(m.dissipation.period_s, 1.0, 0.0, 0.0);
  mon::ChatterCheck chatter(m.chatter);
  (void)chatter;
  mon::FrozenMeasurementCheck frozen(m.frozen);
  (void)frozen;
  mon::LambdaSchedulerConfig lc = m.lambda_scheduler;
  lc.lambda_nominal = 1.0;
  mon::LambdaScheduler sched(lc);
  (void)sched;
  mon::PassivityPort port(m.passivity);
  (void)port;
  mon::Supervisor sup(m.supervisor);
  (void)sup;
  return 0;
}
