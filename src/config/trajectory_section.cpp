// The `trajectory:` section: method, end rule, rate, Euler convention, limits and one waypoint source.
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string_view>

#include "rotrax/io/input.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/amc.hpp"
#include "rotrax/plan/bounds.hpp"
#include "sections.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

std::string origin_of(const YAML::Node& node, const std::string& file) { return location(node, file); }

// w,x,y,z -> unit quaternion; a (near) zero quaternion has no orientation.
Eigen::Quaterniond unit_quaternion(const YAML::Node& node, const std::string& file, const std::string& key) {
  const auto v = as_doubles(node, file, key + " (w, x, y, z)", 4);
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  // stableNorm: |(1e308, 1, 0, 0)| is 1e308, where norm() overflows to inf and the quotient to 0.
  const double n = q.coeffs().stableNorm();
  if (!(n > 1e-12) || !std::isfinite(n)) {
    fail(node, file, key, "expected a non-zero quaternion [w, x, y, z], got a zero quaternion");
  }
  return Eigen::Quaterniond(q.coeffs() / n);
}

EulerConvention convention(const YAML::Node& node, const std::string& file, const std::string& key) {
  const std::string text = as_string(node, file, key);
  const auto c = EulerConvention::parse(text);
  if (!c) {
    fail(node, file, key,
         "expected an Euler convention (xyz .. zyz static, XYZ .. ZYZ rotating, or e.g. 'ZYX rotating'), got '" + text +
             "'");
  }
  return *c;
}

Eigen::Quaterniond euler_waypoint(const YAML::Node& node, const std::string& file, const std::string& key) {
  check_keys(node, file, key, {"seq", "angles", "degrees"});
  const EulerConvention c = convention(required(node, file, key, "seq"), file, key + ".seq");
  const auto a = as_doubles(required(node, file, key, "angles"), file, key + ".angles", 3);
  const bool degrees = optional_bool(node, file, key, "degrees").value_or(false);
  const double k = degrees ? std::numbers::pi / 180.0 : 1.0;
  return from_euler(Eigen::Vector3d(a[0] * k, a[1] * k, a[2] * k), c);
}

Waypoint list_waypoint(const YAML::Node& node, const std::string& file, const std::string& key) {
  check_keys(node, file, key, {"t", "quat", "euler", "rotvec"});
  Waypoint w;
  w.origin = origin_of(node, file);
  w.t = optional_double(node, file, key, "t");
  if (w.t) require_within(*w.t, -bounds::kMaxDuration, bounds::kMaxDuration, "s", node["t"], file, key + ".t");
  int forms = 0;
  for (const char* f : {"quat", "euler", "rotvec"}) forms += node[f].IsDefined() ? 1 : 0;
  if (forms != 1) {
    fail(node, file, key,
         std::string("expected exactly one of quat, euler, rotvec, got ") + (forms == 0 ? "none" : "several"));
  }
  if (const YAML::Node q = node["quat"]; q.IsDefined()) {
    w.q = unit_quaternion(q, file, key + ".quat");
  } else if (const YAML::Node e = node["euler"]; e.IsDefined()) {
    w.q = euler_waypoint(e, file, key + ".euler");
  } else {
    const auto v = as_doubles(node["rotvec"], file, key + ".rotvec", 3);
    w.q = from_rotvec(Eigen::Vector3d(v[0], v[1], v[2]));
  }
  return w;
}

// One finite number from a CSV field; throws at its column.
double csv_number(std::string_view field, const std::string& where, std::size_t column) {
  while (!field.empty() && (field.front() == ' ' || field.front() == '\t')) {
    field.remove_prefix(1);
    ++column;
  }
  while (!field.empty() && (field.back() == ' ' || field.back() == '\t' || field.back() == '\r')) {
    field.remove_suffix(1);
  }
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
  if (r.ec != std::errc() || r.ptr != field.data() + field.size() || !std::isfinite(v)) {
    throw ConfigError(where + ":" + std::to_string(column) + ": expected a finite number, got " + io::excerpt(field));
  }
  return v;
}

// t,qw,qx,qy,qz per line; an optional header line "t,qw,qx,qy,qz"; '#' comments and blank lines.
std::vector<Waypoint> csv_waypoints(const std::filesystem::path& path, const YAML::Node& node,
                                    const std::string& file) {
  std::optional<io::Input> opened;
  try {
    opened.emplace(path, io::kDataFileCap, "trajectory.waypoints_file");
  } catch (const io::InputError& e) {
    fail(node, file, "trajectory.waypoints_file", e.what());
  }
  io::Input& in = *opened;
  std::vector<Waypoint> out;
  std::string line;
  std::size_t line_no = 0;
  while (in.getline(line)) {
    ++line_no;
    const std::string where = in.name() + ":" + std::to_string(line_no);
    std::string_view text(line);
    if (const auto hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    if (text.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    if (out.empty() && text.find_first_of("tq") != std::string_view::npos &&
        text.find_first_of("0123456789") == std::string_view::npos) {
      continue;  // header
    }
    double v[5];
    std::size_t start = 0;
    std::size_t count = 0;
    while (true) {
      const auto comma = text.find(',', start);
      const auto field = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (count == 5)
        throw ConfigError(where + ":" + std::to_string(start + 1) + ": expected 5 values (t,qw,qx,qy,qz), got more");
      v[count++] = csv_number(field, where, start + 1);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (count != 5) {
      throw ConfigError(where + ":1: expected 5 values (t,qw,qx,qy,qz), got " + std::to_string(count));
    }
    const Eigen::Quaterniond q(v[1], v[2], v[3], v[4]);
    // stableNorm: |(1e308, 1, 0, 0)| is 1e308, where norm() overflows to inf and the quotient to 0.
    const double qn = q.coeffs().stableNorm();
    if (!(qn > 1e-12) || !std::isfinite(qn)) {
      throw ConfigError(where + ":1: zero quaternion (expected a non-zero w,x,y,z)");
    }
    if (!(std::abs(v[0]) <= bounds::kMaxDuration)) {
      throw ConfigError(
          where + ":1: t: expected a time in [-" + std::to_string(static_cast<int>(bounds::kMaxDuration)) + ", " +
          std::to_string(static_cast<int>(bounds::kMaxDuration)) +
          "] s (the documented bound, README \"Bounds\"), got '" + std::string(text.substr(0, text.find(','))) + "'");
    }
    Waypoint w;
    w.t = v[0];
    w.q = Eigen::Quaterniond(q.coeffs() / qn);
    w.origin = where;
    out.push_back(std::move(w));
  }
  try {
    in.check();
  } catch (const io::InputError& e) {
    fail(node, file, "trajectory.waypoints_file", e.what());
  }
  return out;
}

std::vector<Waypoint> amc_waypoints(const YAML::Node& node, const std::string& file,
                                    const std::filesystem::path& config_file, JobConfig& job) {
  const std::string key = "trajectory.waypoints_amc";
  check_keys(node, file, key, {"file", "bone", "every", "fps", "first", "count"});
  AmcSelection sel;
  const auto path = resolve_path(config_file, required_string(node, file, key, "file"));
  job.inputs.push_back({key + ".file", path});
  sel.bone = optional_string(node, file, key, "bone").value_or("root");
  if (const auto every = optional_int(node, file, key, "every")) {
    if (*every < 1)
      fail(node["every"], file, key + ".every", "expected an integer >= 1, got " + std::to_string(*every));
    sel.every = static_cast<std::size_t>(*every);
  }
  if (const auto fps = optional_double(node, file, key, "fps"))
    sel.fps = require_positive(*fps, node["fps"], file, key + ".fps");
  if (const auto first = optional_int(node, file, key, "first")) {
    if (*first < 0)
      fail(node["first"], file, key + ".first", "expected an integer >= 0, got " + std::to_string(*first));
    sel.first = static_cast<std::size_t>(*first);
  }
  if (const auto count = optional_int(node, file, key, "count")) {
    if (*count < 2)
      fail(node["count"], file, key + ".count", "expected an integer >= 2, got " + std::to_string(*count));
    sel.count = static_cast<std::size_t>(*count);
  }
  try {
    return read_amc_waypoints(path, sel);
  } catch (const AmcError& e) {
    fail(node, file, key, e.what());
  }
}

Limits parse_limits(const YAML::Node& node, const std::string& file) {
  const std::string key = "trajectory.limits";
  check_keys(node, file, key, {"max_angular_velocity", "max_angular_acceleration", "max_angular_jerk", "enforce"});
  Limits l;
  if (const auto v = optional_double(node, file, key, "max_angular_velocity")) {
    l.max_angular_velocity =
        require_within(require_positive(*v, node["max_angular_velocity"], file, key + ".max_angular_velocity"),
                       bounds::kMinLimitVelocity, bounds::kMaxAngularVelocity, "rad/s", node["max_angular_velocity"],
                       file, key + ".max_angular_velocity");
  }
  if (const auto a = optional_double(node, file, key, "max_angular_acceleration")) {
    l.max_angular_acceleration =
        require_within(require_positive(*a, node["max_angular_acceleration"], file, key + ".max_angular_acceleration"),
                       bounds::kMinLimitAcceleration, bounds::kMaxAngularAcceleration, "rad/s^2",
                       node["max_angular_acceleration"], file, key + ".max_angular_acceleration");
  }
  if (const auto j = optional_double(node, file, key, "max_angular_jerk")) {
    l.max_angular_jerk = require_positive(*j, node["max_angular_jerk"], file, key + ".max_angular_jerk");
  }
  if (const auto e = optional_string(node, file, key, "enforce")) {
    if (*e == "error") {
      l.enforce = Limits::Enforce::error;
    } else if (*e == "stretch") {
      l.enforce = Limits::Enforce::stretch;
    } else {
      fail(node["enforce"], file, key + ".enforce", "expected error or stretch, got '" + *e + "'");
    }
  }
  return l;
}

}  // namespace

void parse_trajectory(const YAML::Node& node, const std::string& file, const std::filesystem::path& config_file,
                      JobConfig& job) {
  const std::string key = "trajectory";
  check_keys(node, file, key,
             {"method", "ends", "rate_hz", "euler", "limits", "waypoints", "waypoints_file", "waypoints_amc"});
  if (const auto m = optional_string(node, file, key, "method")) {
    if (*m == "bezier") {
      job.plan.method = Method::bezier;
    } else if (*m == "slerp") {
      job.plan.method = Method::slerp;
    } else if (*m == "c2") {
      job.plan.method = Method::c2;
    } else {
      fail(node["method"], file, "trajectory.method", "expected bezier, slerp or c2, got '" + *m + "'");
    }
  }
  if (const auto e = optional_string(node, file, key, "ends")) {
    if (*e == "lecture") {
      job.plan.ends = Ends::lecture;
    } else if (*e == "rest") {
      job.plan.ends = Ends::rest;
    } else if (*e == "natural") {
      job.plan.ends = Ends::natural;
    } else if (*e == "scipy") {
      job.plan.ends = Ends::scipy;
    } else {
      fail(node["ends"], file, "trajectory.ends", "expected lecture, rest, natural or scipy, got '" + *e + "'");
    }
    if (job.plan.ends == Ends::rest && job.plan.method == Method::slerp) {
      fail(node["ends"], file, "trajectory.ends",
           "rest needs method: bezier or c2 (slerp has no end control points: its segments move at constant speed)");
    }
    if ((job.plan.ends == Ends::natural || job.plan.ends == Ends::scipy) && job.plan.method != Method::c2) {
      fail(node["ends"], file, "trajectory.ends",
           "'" + *e + "' needs method: c2 (it fixes the end rates of the C2 spline; bezier takes lecture or rest)");
    }
  }
  if (const auto r = optional_double(node, file, key, "rate_hz")) {
    job.rate_hz = require_within(require_positive(*r, node["rate_hz"], file, "trajectory.rate_hz"), bounds::kMinRateHz,
                                 bounds::kMaxRateHz, "Hz", node["rate_hz"], file, "trajectory.rate_hz");
  }
  if (const YAML::Node e = node["euler"]; e.IsDefined()) job.euler = convention(e, file, "trajectory.euler");
  if (const YAML::Node l = node["limits"]; l.IsDefined()) {
    job.plan.limits = parse_limits(l, file);
    if (job.plan.limits.max_angular_jerk > 0.0 && job.plan.method != Method::c2) {
      fail(l["max_angular_jerk"], file, "trajectory.limits.max_angular_jerk",
           std::string("needs method: c2 (") + (job.plan.method == Method::bezier ? "bezier" : "slerp") +
               " is not C2: its angular acceleration jumps at every waypoint, so its jerk is unbounded)");
    }
  }

  int sources = 0;
  for (const char* s : {"waypoints", "waypoints_file", "waypoints_amc"}) sources += node[s].IsDefined() ? 1 : 0;
  if (sources != 1) {
    fail(node, file, key,
         std::string("expected exactly one of waypoints, waypoints_file, waypoints_amc, got ") +
             (sources == 0 ? "none" : "several"));
  }
  if (const YAML::Node list = node["waypoints"]; list.IsDefined()) {
    require_sequence(list, file, "trajectory.waypoints");
    for (std::size_t i = 0; i < list.size(); ++i) {
      job.plan.waypoints.push_back(list_waypoint(list[i], file, "trajectory.waypoints[" + std::to_string(i) + "]"));
    }
    std::size_t timed = 0;
    for (const auto& w : job.plan.waypoints) timed += w.t ? 1 : 0;
    if (timed != 0 && timed != job.plan.waypoints.size()) {
      fail(list, file, "trajectory.waypoints",
           "either every waypoint has a time t or none has (" + std::to_string(timed) + " of " +
               std::to_string(job.plan.waypoints.size()) + " have one)");
    }
  } else if (const YAML::Node csv = node["waypoints_file"]; csv.IsDefined()) {
    const auto path = resolve_path(config_file, as_string(csv, file, "trajectory.waypoints_file"));
    job.inputs.push_back({"trajectory.waypoints_file", path});
    job.plan.waypoints = csv_waypoints(path, csv, file);
  } else {
    job.plan.waypoints = amc_waypoints(node["waypoints_amc"], file, config_file, job);
  }
  if (job.plan.waypoints.size() < 2) {
    fail(node, file, key, "expected at least 2 waypoints, got " + std::to_string(job.plan.waypoints.size()));
  }
}

}  // namespace rotrax::config
