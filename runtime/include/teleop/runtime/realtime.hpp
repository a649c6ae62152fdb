// Process set-up for the 1 kHz loops: memory locking, SCHED_FIFO, timer slack, CPU
// affinity. Each call reports failure (e.g. missing CAP_SYS_NICE) instead of throwing,
// so a node can run unprivileged and say what it could not get.
#pragma once

#include <string>

namespace teleop::runtime {

struct RealtimeOptions {
  bool lock_memory = false;     // mlockall(MCL_CURRENT | MCL_FUTURE)
  int fifo_priority = 0;        // > 0: SCHED_FIFO with this priority for the calling thread
  int cpu = -1;                 // >= 0: pin the calling thread to this CPU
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

// Before creating DDS participants: threads created from now on by this thread inherit
// SCHED_FIFO at loop_priority - 10 (at least 1), so a busy host cannot starve the receive path
// below a SCHED_FIFO loop (measured: 50-100 ms silences under two compiler jobs without it).
// loop_priority <= 0 does nothing. Best effort: a refusal shows later in apply_realtime's report.
void set_inherited_priority_for_helper_threads(int loop_priority);

}  // namespace teleop::runtime
