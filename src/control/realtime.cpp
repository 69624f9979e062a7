#include "rotrax/control/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace rotrax {

namespace {
std::string reason(int err) { return std::string(std::strerror(err)) + "; running on without it"; }

// Touches kStackPrefault bytes of this (the loop's) thread's stack once its memory is locked
// (MCL_FUTURE), so those pages are resident before the first cycle: a cycle that first reaches
// deeper stack (the online generator's settle keeps about 15 KB of arrays) takes no page fault.
constexpr std::size_t kStackPrefault = 256 * 1024;
[[gnu::noinline]] void prefault_stack() noexcept {
  volatile unsigned char buffer[kStackPrefault];
  for (std::size_t i = 0; i < kStackPrefault; i += 4096) buffer[i] = 0;
  static_cast<void>(buffer[0]);  // a volatile read: the writes above are kept
}
}  // namespace

RealtimeResult apply_realtime(const RealtimeOptions& options) {
  RealtimeResult result;
  if (options.timer_slack_ns > 0 && prctl(PR_SET_TIMERSLACK, options.timer_slack_ns, 0, 0, 0) != 0) {
    result.notices.push_back("timer slack " + std::to_string(options.timer_slack_ns) + " ns refused: " + reason(errno));
  }
  if (!options.enabled) return result;

  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      result.locked = true;
      prefault_stack();
    } else {
      result.notices.push_back("mlockall not permitted: " + reason(errno));
    }
  }
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(options.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err == 0) {
      result.pinned = true;
    } else {
      result.notices.push_back("CPU affinity " + std::to_string(options.cpu) + " refused: " + reason(err));
    }
  }
  sched_param param{};
  param.sched_priority = options.priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (err == 0) {
    result.fifo = true;
  } else {
    result.notices.push_back("SCHED_FIFO priority " + std::to_string(options.priority) +
                             " not permitted: " + reason(err));
  }
  return result;
}

}  // namespace rotrax
