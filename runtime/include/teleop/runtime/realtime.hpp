// Process set-up for the 1 kHz loops: memory locking, SCHED_FIFO, timer slack, CPU
// affinity. Each call reports failure (e.g. missing CAP_SYS_NICE) instead of throwing,
// so a node can run unprivileged and say what it could not get.
#pragma once

#include <string>

namespace teleop::runtime {

struct RealtimeOptions {
  bool lock_memory = false;   // mlockall(MCL_CURRENT | MCL_FUTURE)
  int fifo_priority = 0;      // > 0: SCHED_FIFO with this priority for the calling thread
  int cpu = -1;               // >= 0: pin the calling thread to this CPU
  bool timer_slack_1ns = true;  // prctl(PR_SET_TIMERSLACK, 1): default slack is 50 us
};

struct RealtimeReport {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  bool timer_slack_set = false;
  std::string problems;  // one line per request that failed, empty when all succeeded
};

// Applies the options to the calling thread (and process for mlockall).
[[nodiscard]] RealtimeReport apply_realtime(const RealtimeOptions& options);

}  // namespace teleop::runtime
