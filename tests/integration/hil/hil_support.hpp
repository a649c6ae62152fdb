// What every hardware-in-the-loop session of tests/integration/hil starts: a node on the rig's
// scenario over Cyclone DDS, and the emulated rig (the scenario's PCC plant behind the valves,
// 120 Hz motion capture with 0.1 mm marker noise), with the options docs/hil.md runs them with.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace teleop::test::hil {

inline const std::string kScenario = std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/planar_rtsbt_rig.yaml";
// SCHED_FIFO for both nodes and the emulator (best effort: without the capability they run
// normally and say so). A starved emulator stalls the board's clock, and its 200 ms host-silence
// watchdog then latches a fault: a loaded 2-core host, not the code, would fail the test.
inline const std::string kNodeFifo = "80";
inline const std::string kEmulatorFifo = "70";

// teleop_leader or teleop_follower for `duration` seconds, lenient on the peer (30 s to appear,
// 1 s hold timeout and late margin), then `extra`.
inline std::vector<std::string> node_args(const std::string& exe, int domain, const std::string& log,
                                          const std::string& duration, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{exe,
                             "--config",
                             kScenario,
                             "--dds",
                             "cyclonedds",
                             "--domain",
                             std::to_string(domain),
                             "--log",
                             log,
                             "--duration",
                             duration,
                             "--no-plots",
                             "--peer-timeout",
                             "30",
                             "--hold-timeout",
                             "1",
                             "--late-margin",
                             "1",
                             "--fifo",
                             kNodeFifo};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// teleop_pneumatic_emulator on `link` with its NatNet server on `port`, stopping after
// `duration_s`; `boot_ms` is the board's boot delay (at start and after a board_reset).
inline std::vector<std::string> emulator_args(const std::string& link, std::uint16_t port, int duration_s,
                                              int boot_ms = 200) {
  return {TELEOP_PNEUMATIC_EMULATOR,
          "--scenario",
          kScenario,
          "--link",
          link,
          "--boot-delay-ms",
          std::to_string(boot_ms),
          "--natnet",
          "--natnet-port",
          std::to_string(port),
          "--rate",
          "120",
          "--noise",
          "0.0001",
          "--duration-s",
          std::to_string(duration_s),
          "--fifo",
          kEmulatorFifo};
}

}  // namespace teleop::test::hil
