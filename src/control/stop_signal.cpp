#include "rotrax/control/stop_signal.hpp"

#include <csignal>

namespace rotrax {

namespace {
std::atomic<int> g_requests{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free counter");

extern "C" void on_stop_signal(int /*signal*/) { g_requests.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

std::atomic<int>& stop_requests() noexcept { return g_requests; }

void install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace rotrax
