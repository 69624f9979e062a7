// SIGINT / SIGTERM as stop requests: the handler only increments an atomic counter that the
// control loop polls each cycle (LoopSetup::stop_requests): 1 = controlled stop, 2 = stop now.
#pragma once

#include <atomic>

namespace rotrax {

// The process-wide counter (lock-free, async-signal-safe to increment).
[[nodiscard]] std::atomic<int>& stop_requests() noexcept;

// Installs the SIGINT and SIGTERM handlers (sigaction, SA_RESTART). Not real-time; idempotent.
void install_stop_signal_handlers();

}  // namespace rotrax
