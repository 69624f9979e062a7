// The `backend: {type: can, ...}` section: interface, profile (cia402 or raw), joints with node
// ids and scaling, timeouts, bus-load ceiling, candump log, raw frame layouts. See config/can_*.yaml.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "backend_registry.hpp"
#include "rotrax/can/can_backend.hpp"
#include "rotrax/config/job.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

using can::CanConfig;

double positive(const YAML::Node& map, const std::string& file, const std::string& s, const char* key,
                double fallback) {
  const auto v = optional_double(map, file, s, key);
  return v ? require_positive(*v, map[key], file, key_path(s, key)) : fallback;
}

std::int64_t int_in(const YAML::Node& map, const std::string& file, const std::string& s, const char* key,
                    std::int64_t lo, std::int64_t hi, std::optional<std::int64_t> fallback) {
  const auto v =
      fallback ? optional_int(map, file, s, key) : std::optional<std::int64_t>(required_int(map, file, s, key));
  if (!v) return *fallback;
  if (*v < lo || *v > hi) {
    fail(map[key], file, key_path(s, key),
         "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + map[key].Scalar());
  }
  return *v;
}

// The node at `key` ("joints[1].node", "raw.command.fields") below `map`, or the deepest one that
// exists on the way (a value left out and defaulted has no line of its own).
YAML::Node node_at(const YAML::Node& map, const std::string& key) {
  YAML::Node at = map;  // rebound with reset() (operator= would assign into the tree)
  std::size_t pos = 0;
  while (pos < key.size()) {
    const YAML::Node& here = at;  // const access: operator[] must not insert
    YAML::Node next;
    if (key[pos] == '[') {
      const std::size_t close = key.find(']', pos);
      if (close == std::string::npos) return at;
      const std::size_t i = std::stoul(key.substr(pos + 1, close - pos - 1));
      if (!here.IsSequence() || i >= here.size()) return at;
      next.reset(here[i]);
      pos = close + 1;
    } else {
      const std::size_t end = std::min(key.find_first_of(".[", pos), key.size());
      if (!here.IsMap()) return at;
      const YAML::Node child = here[key.substr(pos, end - pos)];
      if (!child.IsDefined()) return at;
      next.reset(child);
      pos = end;
    }
    if (pos < key.size() && key[pos] == '.') ++pos;
    at.reset(next);
  }
  return at;
}

can::RawLayout parse_layout(const YAML::Node& node, const std::string& file, const std::string& s) {
  require_map(node, file, s);
  check_keys(node, file, s, {"id", "extended", "byte_order", "length", "fields"});
  can::RawLayout l;
  l.extended = optional_bool(node, file, s, "extended").value_or(false);
  l.id = static_cast<std::uint32_t>(int_in(node, file, s, "id", 0, l.extended ? 0x1FFFFFFF : 0x7FF, std::nullopt));
  const std::string order = optional_string(node, file, s, "byte_order").value_or("little");
  if (order != "little" && order != "big") {
    fail(node["byte_order"], file, key_path(s, "byte_order"), "expected little or big, got '" + order + "'");
  }
  l.big_endian = order == "big";
  l.len = static_cast<std::uint8_t>(int_in(node, file, s, "length", 0, 8, 8));
  const YAML::Node fields = required(node, file, s, "fields");
  require_sequence(fields, file, key_path(s, "fields"));
  if (fields.size() == 0 || fields.size() > kMaxAxes) {
    fail(fields, file, key_path(s, "fields"), "expected 1 to " + std::to_string(kMaxAxes) + " fields");
  }
  l.count = static_cast<std::uint8_t>(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string fs = key_path(s, "fields") + "[" + std::to_string(i) + "]";
    const YAML::Node f = fields[i];
    require_map(f, file, fs);
    check_keys(f, file, fs, {"offset", "size", "signed", "scale", "unit"});
    can::RawField& r = l.fields[i];
    r.offset = static_cast<std::uint8_t>(int_in(f, file, fs, "offset", 0, 7, std::nullopt));
    r.size = static_cast<std::uint8_t>(int_in(f, file, fs, "size", 1, 4, 2));
    if (r.size == 3) fail(f["size"], file, key_path(fs, "size"), "expected 1, 2 or 4 bytes, got 3");
    r.is_signed = optional_bool(f, file, fs, "signed").value_or(true);
    const double scale = required_double(f, file, fs, "scale");
    if (scale == 0.0) fail(f["scale"], file, key_path(fs, "scale"), "expected a nonzero scale [units per unit angle]");
    const std::string unit = optional_string(f, file, fs, "unit").value_or("rad");
    if (unit != "rad" && unit != "deg")
      fail(f["unit"], file, key_path(fs, "unit"), "expected rad or deg, got '" + unit + "'");
    // scale is per `unit`; the codec wants [units/rad]: per degree x 180/pi.
    r.scale = unit == "deg" ? scale * 180.0 / std::numbers::pi : scale;
  }
  try {
    can::validate(l);
  } catch (const std::invalid_argument& e) {
    fail(node, file, s, e.what());
  }
  return l;
}

can::CanJoint parse_joint(const YAML::Node& j, const std::string& file, const std::string& s, can::CanProfile profile) {
  require_map(j, file, s);
  check_keys(j, file, s, {"name", "node", "counts_per_rev", "gear_ratio", "sign", "offset", "limits"});
  can::CanJoint c;
  c.name = required_string(j, file, s, "name");
  if (profile == can::CanProfile::cia402) {
    c.node = static_cast<std::uint8_t>(int_in(j, file, s, "node", 1, 127, std::nullopt));
  } else {
    // Raw frames scale by their field's `scale`; only sign and offset apply per joint.
    for (const char* k : {"node", "counts_per_rev", "gear_ratio", "limits"}) {
      if (j[k].IsDefined()) fail(j[k], file, key_path(s, k), "is for profile: cia402 (this one is raw)");
    }
  }
  c.scale.counts_per_rev = positive(j, file, s, "counts_per_rev", c.scale.counts_per_rev);
  c.scale.gear_ratio = positive(j, file, s, "gear_ratio", c.scale.gear_ratio);
  c.scale.sign = optional_double(j, file, s, "sign").value_or(1.0);
  c.scale.offset = optional_double(j, file, s, "offset").value_or(0.0);
  if (const YAML::Node lim = j["limits"]; lim.IsDefined()) {
    const auto v = as_doubles(lim, file, key_path(s, "limits"), 2);
    c.min_angle = v[0];
    c.max_angle = v[1];
  }
  return c;
}

}  // namespace

BackendFactory parse_can_backend(const YAML::Node& backend, const std::string& file, const JobOverrides& overrides) {
  const std::string s = "backend";
  check_keys(backend, file, s,
             {"type", "stream", "interface", "profile", "bitrate", "bus_load_ceiling", "heartbeat_period_s",
              "heartbeat_timeout_s", "sdo_timeout_s", "boot_timeout_s", "enable_timeout_s", "quick_stop_timeout_s",
              "send_budget", "max_dropped_cycles", "velocity_offset", "velocity_feedback", "log", "joints", "raw"});
  CanConfig c;
  c.interface = required_string(backend, file, s, "interface");
  const std::string profile = optional_string(backend, file, s, "profile").value_or("cia402");
  if (profile != "cia402" && profile != "raw") {
    fail(backend["profile"], file, "backend.profile", "expected cia402 or raw, got '" + profile + "'");
  }
  c.profile = profile == "raw" ? can::CanProfile::raw : can::CanProfile::cia402;
  c.bitrate = positive(backend, file, s, "bitrate", c.bitrate);
  c.bus_load_ceiling = positive(backend, file, s, "bus_load_ceiling", c.bus_load_ceiling);
  c.heartbeat_period_s = optional_seconds(backend, file, s, "heartbeat_period_s", c.heartbeat_period_s, false);
  c.heartbeat_timeout_s = optional_seconds(backend, file, s, "heartbeat_timeout_s", 3.5 * c.heartbeat_period_s, false);
  c.sdo_timeout_s = optional_seconds(backend, file, s, "sdo_timeout_s", c.sdo_timeout_s, false);
  c.boot_timeout_s = optional_seconds(backend, file, s, "boot_timeout_s", c.boot_timeout_s, false);
  c.enable_timeout_s = optional_seconds(backend, file, s, "enable_timeout_s", c.enable_timeout_s, false);
  c.quick_stop_timeout_s = positive(backend, file, s, "quick_stop_timeout_s", c.quick_stop_timeout_s);
  c.send_budget = optional_double(backend, file, s, "send_budget").value_or(c.send_budget);
  c.max_dropped_cycles =
      static_cast<int>(int_in(backend, file, s, "max_dropped_cycles", 1, 1000, c.max_dropped_cycles));
  c.velocity_offset = optional_bool(backend, file, s, "velocity_offset").value_or(false);
  c.velocity_feedback = optional_bool(backend, file, s, "velocity_feedback").value_or(false);
  c.log_path = optional_string(backend, file, s, "log").value_or("");
  if (!overrides.can_log.empty()) c.log_path = overrides.can_log;

  const YAML::Node joints = required(backend, file, s, "joints");
  require_sequence(joints, file, "backend.joints");
  if (joints.size() == 0 || joints.size() > kMaxAxes) {
    fail(joints, file, "backend.joints", "expected 1 to " + std::to_string(kMaxAxes) + " joints");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    c.joints.push_back(parse_joint(joints[i], file, "backend.joints[" + std::to_string(i) + "]", c.profile));
  }

  const YAML::Node raw = backend["raw"];
  if (c.profile == can::CanProfile::raw) {
    require_map(raw, file, "backend.raw");
    check_keys(raw, file, "backend.raw", {"command", "feedback", "sync"});
    c.raw_command = parse_layout(required(raw, file, "backend.raw", "command"), file, "backend.raw.command");
    if (raw["feedback"].IsDefined()) c.raw_feedback = parse_layout(raw["feedback"], file, "backend.raw.feedback");
    c.raw_sync = optional_bool(raw, file, "backend.raw", "sync").value_or(false);
  } else if (raw.IsDefined()) {
    fail(raw, file, "backend.raw", "is for profile: raw (this one is cia402)");
  }
  // The rules are can::validate's; here only the key it names is found again for file:line.
  try {
    can::validate(c);
  } catch (const can::CanConfigError& e) {
    fail(node_at(backend, e.key()), file, key_path(s, e.key()), e.expected());
  }
  return [c] { return std::make_unique<can::CanBackend>(c); };
}

}  // namespace rotrax::config
