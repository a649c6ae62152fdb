// libFuzzer target: a QoS profile file (deploy/qos/*.yaml) through load_qos_profile, the
// loader behind --qos of the nodes and tools. Contract: a profile, or QosConfigError naming
// the file; a profile that loads has depth 1..100000 and non-negative durations (0 = infinite).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "teleop/transport/qos.hpp"

namespace tr = teleop::transport;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = teleop::fuzz::write_file("qos.yaml", data, size);
  tr::QosProfile p;
  if (!teleop::fuzz::expect_error<tr::QosConfigError>(path, [&] { p = tr::load_qos_profile(path); })) return 0;
  for (const auto& [name, q] : p.topics) {
    if (q.depth < 1 || q.depth > 100000) finding("qos." + name + ": depth out of 1..100000 accepted");
    if (q.deadline_ns < 0)
      finding("qos." + name + ": negative deadline_ns " + std::to_string(q.deadline_ns) + " accepted");
    if (q.lease_ns < 0) finding("qos." + name + ": negative lease_ns " + std::to_string(q.lease_ns) + " accepted");
  }
  // What the nodes do with a loaded profile: the classes they use, the built-in one for a missing class.
  for (const char* c :
       {tr::kQosState, tr::kQosAnnounce, tr::kQosMonitor, tr::kQosClockSync, tr::kQosPing, tr::kQosCommand}) {
    try {
      (void)p.at_or_builtin(c);
    } catch (const tr::QosConfigError&) {
    }
  }
  return 0;
}
