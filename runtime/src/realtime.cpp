#include "teleop/runtime/realtime.hpp"

#include <algorithm>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>

namespace teleop::runtime {

RealtimeReport apply_realtime(const RealtimeOptions& options) {
  RealtimeReport r;
  auto fail = [&r](const char* what) {
    r.problems += what;
    r.problems += ": ";
    r.problems += std::strerror(errno);
    r.problems += '\n';
  };
  if (options.timer_slack_1ns) {
    if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0) {
      r.timer_slack_set = true;
    } else {
      fail("prctl(PR_SET_TIMERSLACK)");
    }
  }
  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      fail("mlockall");
    }
  }
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      r.pinned = true;
    } else {
      errno = rc;
      fail("pthread_setaffinity_np");
    }
  }
  if (options.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = options.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      r.fifo = true;
    } else {
      errno = rc;
      fail("pthread_setschedparam(SCHED_FIFO)");
    }
  }
  return r;
}

void set_inherited_priority_for_helper_threads(int loop_priority) {
  if (loop_priority <= 0) return;
  RealtimeOptions o;
  o.fifo_priority = std::max(1, loop_priority - 10);
  (void)apply_realtime(o);
}

}  // namespace teleop::runtime
