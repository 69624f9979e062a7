// The `controller:` section: tolerances, goal time, watchdog, stop policy, real-time options.
#include "controller_section.hpp"

#include <algorithm>

#include "rotrax/plan/bounds.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

// A per-axis value [rad]: one number for every axis, a list with one per axis, or a map from axis
// name to number (axes not named keep `fallback`).
std::array<double, kMaxAxes> per_axis_value(const YAML::Node& map, const std::string& file, const std::string& key,
                                            const std::vector<std::string>& axes, std::array<double, kMaxAxes> fallback,
                                            bool zero_allowed) {
  const YAML::Node node = map[key];
  if (!node.IsDefined()) return fallback;
  const std::string path = key_path("controller", key);
  auto check = [&](double v, const YAML::Node& at, const std::string& k) {
    return zero_allowed ? require_non_negative(v, at, file, k) : require_positive(v, at, file, k);
  };
  std::array<double, kMaxAxes> out = fallback;
  if (node.IsScalar()) {
    const double v = check(as_double(node, file, path), node, path);
    std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(axes.size()), v);
  } else if (node.IsSequence()) {
    const auto values = as_doubles(node, file, path, axes.size());
    for (std::size_t i = 0; i < values.size(); ++i) out[i] = check(values[i], node[i], path);
  } else if (node.IsMap()) {
    for (const auto& item : node) {
      const std::string name = as_string(item.first, file, path);
      const auto it = std::find(axes.begin(), axes.end(), name);
      if (it == axes.end()) {
        std::string allowed;
        for (const auto& a : axes) allowed += (allowed.empty() ? "" : ", ") + a;
        fail(item.first, file, path, "unknown axis '" + name + "' (axes: " + allowed + ")");
      }
      const std::string k = path + "." + name;
      out[static_cast<std::size_t>(it - axes.begin())] = check(as_double(item.second, file, k), item.second, k);
    }
  } else {
    fail(node, file, path,
         "expected a number, a list of " + std::to_string(axes.size()) +
             " numbers or a map from axis name to number, got " + describe(node));
  }
  return out;
}

}  // namespace

hal::CommandKind parse_stream(const YAML::Node& backend, const std::string& file, const JobConfig& job) {
  const YAML::Node node = backend["stream"];
  const std::string s = as_string(node, file, "backend.stream");
  if (s == "euler") return hal::CommandKind::euler;
  if (s == "joints") {
    if (!job.mount) fail(node, file, "backend.stream", "joints needs a mount: section (or stream euler)");
    return hal::CommandKind::joints;
  }
  fail(node, file, "backend.stream", "expected joints or euler, got '" + s + "'");
}

ControllerConfig parse_controller(const YAML::Node& node, const std::string& file,
                                  const std::vector<std::string>& axis_names) {
  ControllerConfig c;
  if (!node.IsDefined() || node.IsNull()) return c;
  require_map(node, file, "controller");
  check_keys(node, file, "controller",
             {"path_tolerance", "goal_tolerance", "goal_time", "start_tolerance", "watchdog_cycles",
              "activation_cycles", "stop", "realtime", "target_timeout"});
  c.path_tolerance = per_axis_value(node, file, "path_tolerance", axis_names, c.path_tolerance, true);
  c.goal_tolerance = per_axis_value(node, file, "goal_tolerance", axis_names, c.goal_tolerance, false);
  c.start_tolerance = per_axis_value(node, file, "start_tolerance", axis_names, c.start_tolerance, false);
  if (const auto v = optional_double(node, file, "controller", "goal_time")) {
    c.goal_time = require_within(require_non_negative(*v, node["goal_time"], file, "controller.goal_time"), 0.0,
                                 bounds::kMaxGoalTime, "s", node["goal_time"], file, "controller.goal_time");
  }
  if (const auto v = optional_double(node, file, "controller", "target_timeout")) {
    c.target_timeout =
        require_within(require_non_negative(*v, node["target_timeout"], file, "controller.target_timeout"), 0.0,
                       bounds::kMaxTimeout, "s", node["target_timeout"], file, "controller.target_timeout");
  }
  auto cycles = [&](const char* key, std::uint32_t fallback) {
    const auto v = optional_int(node, file, "controller", key);
    if (!v) return fallback;
    if (*v < 1 || *v > 1'000'000) {
      fail(node[key], file, key_path("controller", key),
           "expected a cycle count in 1..1000000, got " + node[key].Scalar());
    }
    return static_cast<std::uint32_t>(*v);
  };
  c.watchdog_cycles = cycles("watchdog_cycles", c.watchdog_cycles);
  c.activation_cycles = cycles("activation_cycles", c.activation_cycles);

  if (const YAML::Node stop = node["stop"]; stop.IsDefined()) {
    require_map(stop, file, "controller.stop");
    check_keys(stop, file, "controller.stop", {"policy", "deceleration", "hold_time"});
    if (const auto p = optional_string(stop, file, "controller.stop", "policy")) {
      if (*p == "hold") {
        c.stop_policy = StopPolicy::hold;
      } else if (*p == "decelerate") {
        c.stop_policy = StopPolicy::decelerate;
      } else {
        fail(stop["policy"], file, "controller.stop.policy", "expected hold or decelerate, got '" + *p + "'");
      }
    }
    if (const auto d = optional_double(stop, file, "controller.stop", "deceleration")) {
      c.stop_deceleration =
          require_within(require_positive(*d, stop["deceleration"], file, "controller.stop.deceleration"),
                         bounds::kMinStopDeceleration, bounds::kMaxStopDeceleration, "rad/s^2", stop["deceleration"],
                         file, "controller.stop.deceleration");
    }
    if (const auto h = optional_double(stop, file, "controller.stop", "hold_time")) {
      c.stop_hold_time =
          require_within(require_non_negative(*h, stop["hold_time"], file, "controller.stop.hold_time"), 0.0,
                         bounds::kMaxHoldTime, "s", stop["hold_time"], file, "controller.stop.hold_time");
    }
  }

  if (const YAML::Node rt = node["realtime"]; rt.IsDefined()) {
    require_map(rt, file, "controller.realtime");
    check_keys(rt, file, "controller.realtime", {"enabled", "priority", "lock_memory", "cpu"});
    // Off unless asked for: a `realtime:` section that only sets a priority or a CPU does not
    // turn on SCHED_FIFO and mlockall.
    c.realtime.enabled = optional_bool(rt, file, "controller.realtime", "enabled").value_or(false);
    if (const auto p = optional_int(rt, file, "controller.realtime", "priority")) {
      if (*p < 1 || *p > 99)
        fail(rt["priority"], file, "controller.realtime.priority", "expected 1..99, got " + rt["priority"].Scalar());
      c.realtime.priority = static_cast<int>(*p);
    }
    c.realtime.lock_memory =
        optional_bool(rt, file, "controller.realtime", "lock_memory").value_or(c.realtime.lock_memory);
    if (const auto cpu = optional_int(rt, file, "controller.realtime", "cpu")) {
      if (*cpu < -1 || *cpu > 1023)
        fail(rt["cpu"], file, "controller.realtime.cpu",
             "expected -1 (any) or a CPU number, got " + rt["cpu"].Scalar());
      c.realtime.cpu = static_cast<int>(*cpu);
    }
  }
  return c;
}

}  // namespace rotrax::config

namespace rotrax {

std::vector<std::string> streamed_axis_names(const JobConfig& job) {
  std::vector<std::string> names;
  if (job.stream == hal::CommandKind::joints && job.mount) {
    for (const auto& j : job.mount->joints) names.push_back(j.name);
  } else {
    names = {"e1", "e2", "e3"};
  }
  return names;
}

}  // namespace rotrax
