// Real-time setup of the calling thread: always a small timer slack (an unprivileged prctl, so
// absolute-deadline sleeps are not rounded up by the kernel's default 50 us slack); optionally
// SCHED_FIFO priority, mlockall, CPU affinity. Each step that the process may not take is
// reported once as a notice; the run goes on.
#pragma once

#include <string>
#include <vector>

namespace rotrax {

struct RealtimeOptions {
  bool enabled = false;              // ask for any of the below at all
  int priority = 80;                 // SCHED_FIFO priority, 1..99
  bool lock_memory = true;           // mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;                      // pin to this CPU; -1 = leave the affinity alone
  unsigned long timer_slack_ns = 1;  // [ns] PR_SET_TIMERSLACK, applied even when !enabled; 0 = kernel default
};

struct RealtimeResult {
  bool fifo = false;                 // SCHED_FIFO granted
  bool locked = false;               // memory locked
  bool pinned = false;               // affinity set
  std::vector<std::string> notices;  // one line per refused step, e.g. "SCHED_FIFO 80 not permitted (...)"
};

// Not real-time; call once on the loop thread before the first cycle.
[[nodiscard]] RealtimeResult apply_realtime(const RealtimeOptions& options);

}  // namespace rotrax
