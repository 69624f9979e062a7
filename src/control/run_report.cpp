// Names of a run's outcome, stop reason and stop action (rotrax/control/run_report.hpp), as the
// report and the summary print them.
#include "rotrax/control/run_report.hpp"

namespace rotrax {

std::string_view to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::completed: return "completed";
    case Outcome::aborted: return "aborted";
    case Outcome::interrupted: return "interrupted";
    case Outcome::refused: return "refused";
  }
  return "unknown";
}

std::string_view to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::none: return "none";
    case StopReason::path_tolerance: return "path_tolerance";
    case StopReason::goal_tolerance: return "goal_tolerance";
    case StopReason::watchdog: return "watchdog";
    case StopReason::read_error: return "read_error";
    case StopReason::write_error: return "write_error";
    case StopReason::activation_failed: return "activation_failed";
    case StopReason::no_initial_feedback: return "no_initial_feedback";
    case StopReason::start_mismatch: return "start_mismatch";
    case StopReason::signal: return "signal";
    case StopReason::second_signal: return "second_signal";
    case StopReason::stop_command: return "stop_command";
    case StopReason::target_timeout: return "target_timeout";
    case StopReason::axis_limit: return "axis_limit";
  }
  return "unknown";
}

std::string_view to_string(StopAction a) noexcept {
  switch (a) {
    case StopAction::none: return "none";
    case StopAction::held: return "held";
    case StopAction::decelerated: return "decelerated";
    case StopAction::immediate: return "immediate";
  }
  return "unknown";
}

}  // namespace rotrax
