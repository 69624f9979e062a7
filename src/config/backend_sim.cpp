// The `backend: {type: sim, ...}` section: servo parameters, initial positions, injected faults.
#include <array>
#include <stdexcept>
#include <utility>

#include "backend/sim_backend.hpp"
#include "backend_registry.hpp"
#include "rotrax/config/job.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

constexpr std::array<std::pair<std::string_view, sim::FaultKind>, 7> kFaults{{
    {"feedback_frozen", sim::FaultKind::feedback_frozen},
    {"feedback_dropped", sim::FaultKind::feedback_dropped},
    {"feedback_delayed", sim::FaultKind::feedback_delayed},
    {"joint_stuck", sim::FaultKind::joint_stuck},
    {"joint_slowed", sim::FaultKind::joint_slowed},
    {"write_failure", sim::FaultKind::write_failure},
    {"disconnect", sim::FaultKind::disconnect},
}};

constexpr std::array<std::pair<std::string_view, hal::Status>, 4> kWriteErrors{{
    {"timeout", hal::Status::timeout},
    {"comm_error", hal::Status::comm_error},
    {"device_fault", hal::Status::device_fault},
    {"disconnected", hal::Status::disconnected},
}};

template <typename T, std::size_t N>
T lookup(const std::array<std::pair<std::string_view, T>, N>& table, const YAML::Node& node, const std::string& file,
         const std::string& key) {
  const std::string name = as_string(node, file, key);
  std::string allowed;
  for (const auto& [n, value] : table) {
    if (n == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(n);
  }
  fail(node, file, key, "expected one of " + allowed + ", got '" + name + "'");
}

std::uint64_t cycle_count(const YAML::Node& map, const std::string& file, const std::string& section, const char* key,
                          std::uint64_t fallback) {
  const auto v = optional_int(map, file, section, key);
  if (!v) return fallback;
  if (*v < 0) fail(map[key], file, key_path(section, key), "expected a cycle count >= 0, got " + map[key].Scalar());
  return static_cast<std::uint64_t>(*v);
}

sim::ServoParams parse_servo(const YAML::Node& node, const std::string& file) {
  sim::ServoParams p;
  if (!node.IsDefined()) return p;
  const std::string s = "backend.servo";
  require_map(node, file, s);
  check_keys(
      node, file, s,
      {"bandwidth_hz", "lag_s", "max_velocity", "max_acceleration", "encoder_resolution", "noise_stddev", "seed"});
  if (const auto v = optional_double(node, file, s, "bandwidth_hz")) {
    p.bandwidth_hz = require_positive(*v, node["bandwidth_hz"], file, s + ".bandwidth_hz");
  }
  auto non_negative = [&](const char* key, double fallback) {
    const auto v = optional_double(node, file, s, key);
    return v ? require_non_negative(*v, node[key], file, key_path(s, key)) : fallback;
  };
  p.lag_s = non_negative("lag_s", p.lag_s);
  p.max_velocity = non_negative("max_velocity", p.max_velocity);
  p.max_acceleration = non_negative("max_acceleration", p.max_acceleration);
  p.encoder_resolution = non_negative("encoder_resolution", p.encoder_resolution);
  p.noise_stddev = non_negative("noise_stddev", p.noise_stddev);
  if (const auto seed = optional_int(node, file, s, "seed")) {
    if (*seed < 0) fail(node["seed"], file, s + ".seed", "expected an integer >= 0, got " + node["seed"].Scalar());
    p.seed = static_cast<std::uint64_t>(*seed);
  }
  return p;
}

sim::Fault parse_fault(const YAML::Node& node, const std::string& file, const std::string& s) {
  require_map(node, file, s);
  check_keys(node, file, s, {"type", "at_cycle", "cycles", "axis", "delay_cycles", "factor", "status"});
  sim::Fault f;
  f.kind = lookup(kFaults, required(node, file, s, "type"), file, s + ".type");
  f.at_cycle = cycle_count(node, file, s, "at_cycle", 0);
  f.cycles = cycle_count(node, file, s, "cycles", 0);
  if (const auto axis = optional_int(node, file, s, "axis")) {
    if (*axis < -1 || *axis >= static_cast<std::int64_t>(kMaxAxes)) {
      fail(node["axis"], file, s + ".axis",
           "expected an axis index 0.." + std::to_string(kMaxAxes - 1) + " or -1 (all), got " + node["axis"].Scalar());
    }
    f.axis = static_cast<int>(*axis);
  }
  if (const auto d = optional_int(node, file, s, "delay_cycles")) {
    if (*d < 1 || *d > 100'000)
      fail(node["delay_cycles"], file, s + ".delay_cycles", "expected 1..100000, got " + node["delay_cycles"].Scalar());
    f.delay_cycles = static_cast<std::uint32_t>(*d);
  } else if (f.kind == sim::FaultKind::feedback_delayed) {
    fail(node, file, s + ".delay_cycles", "required for feedback_delayed");
  }
  if (const auto factor = optional_double(node, file, s, "factor")) {
    if (!(*factor > 0.0 && *factor < 1.0))
      fail(node["factor"], file, s + ".factor", "expected a value in (0, 1), got " + node["factor"].Scalar());
    f.factor = *factor;
  }
  if (const YAML::Node st = node["status"]; st.IsDefined()) f.status = lookup(kWriteErrors, st, file, s + ".status");
  return f;
}

}  // namespace

BackendFactory parse_sim_backend(const YAML::Node& backend, const std::string& file) {
  check_keys(backend, file, "backend", {"type", "stream", "servo", "initial_position", "faults"});
  sim::SimConfig config;
  config.servo = parse_servo(backend["servo"], file);
  if (const YAML::Node init = backend["initial_position"]; init.IsDefined()) {
    config.initial_position = as_doubles(init, file, "backend.initial_position");
    if (config.initial_position.empty() || config.initial_position.size() > kMaxAxes) {
      fail(init, file, "backend.initial_position", "expected 1 to " + std::to_string(kMaxAxes) + " values [rad]");
    }
  }
  if (const YAML::Node faults = backend["faults"]; faults.IsDefined()) {
    require_sequence(faults, file, "backend.faults");
    for (std::size_t i = 0; i < faults.size(); ++i) {
      config.faults.push_back(parse_fault(faults[i], file, "backend.faults[" + std::to_string(i) + "]"));
    }
  }
  try {
    const sim::SimBackend check(config);
  } catch (const std::invalid_argument& e) {
    fail(backend, file, "backend", e.what());
  }
  return [config] { return std::make_unique<sim::SimBackend>(config); };
}

}  // namespace rotrax::config
