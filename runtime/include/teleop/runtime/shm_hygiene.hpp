// Start-up hygiene for Fast DDS shared memory: writers that were killed leave
// /dev/shm/fast_datasharing_* (and fastrtps_*) files behind, which later participants may
// try to attach to. Files no live process has mapped or open are removed.
#pragma once

#include <string>
#include <vector>

namespace teleop::runtime {

struct ShmCleanup {
  std::vector<std::string> removed;  // file names removed
  std::vector<std::string> in_use;   // stale-looking names still mapped/open by a process
};

// Scans dir (default /dev/shm) for Fast DDS segment files; removes the unused ones.
[[nodiscard]] ShmCleanup remove_stale_fastdds_shm(const std::string& dir = "/dev/shm");

}  // namespace teleop::runtime
