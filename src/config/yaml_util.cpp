#include "yaml_util.hpp"

#include "rotrax/plan/bounds.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <system_error>

#include "rotrax/config/job.hpp"
#include "rotrax/io/input.hpp"

namespace rotrax::config {
namespace {

std::string format_double(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string mark_text(const YAML::Mark& m, const std::string& file) {
  if (m.is_null()) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// The closest allowed key if it is plausibly a typo: at most a third of the key's length
// (and at least 1) edits away.
std::optional<std::string_view> closest(std::string_view key, std::initializer_list<std::string_view> allowed) {
  std::optional<std::string_view> best;
  std::size_t best_d = std::max<std::size_t>(1, key.size() / 3) + 1;
  for (auto a : allowed) {
    const auto d = edit_distance(key, a);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  return best;
}

}  // namespace

YamlFile load_yaml_file(const std::filesystem::path& path) {
  std::string text;
  try {
    text = io::read_file(path, io::kJobFileCap, "the job file");
  } catch (const io::InputError& e) {
    throw ConfigError(e.what());
  }
  return parse_yaml_text(text, path);
}

YamlFile parse_yaml_text(const std::string& text, const std::filesystem::path& path) {
  YamlFile f;
  f.path = path;
  f.name = io::show_path(path);
  try {
    f.root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(mark_text(e.mark, f.name) + ": YAML syntax error: " + e.msg);
  }
  if (!f.root || f.root.IsNull()) throw ConfigError(f.name + ": the file is empty (expected a YAML mapping)");
  return f;
}

std::string location(const YAML::Node& node, const std::string& file) {
  if (!node.IsDefined()) return file;
  return mark_text(node.Mark(), file);
}

void fail(const YAML::Node& at, const std::string& file, std::string_view key, std::string_view what) {
  std::string msg = location(at, file);
  msg += ": ";
  if (!key.empty()) {
    msg += io::escape(key, 80);  // a key name comes from the file
    msg += ": ";
  }
  msg += what;
  throw ConfigError(msg);
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a mapping";
  return io::excerpt(node.Scalar());  // a short escaped excerpt, never the whole value
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

void require_map(const YAML::Node& node, const std::string& file, std::string_view key) {
  // IsDefined() first: an invalid (zombie) node, e.g. a key looked up below a missing one, throws
  // YAML::InvalidNode from IsMap() (found by fuzz_job_yaml).
  if (!node.IsDefined() || !node.IsMap()) fail(node, file, key, "expected a mapping, got " + describe(node));
}

void require_sequence(const YAML::Node& node, const std::string& file, std::string_view key,
                      std::optional<std::size_t> size) {
  if (!node.IsDefined() || !node.IsSequence()) fail(node, file, key, "expected a sequence, got " + describe(node));
  if (size && node.size() != *size) {
    fail(node, file, key, "expected " + std::to_string(*size) + " items, got " + std::to_string(node.size()));
  }
}

void check_keys(const YAML::Node& map, const std::string& file, std::string_view section,
                std::initializer_list<std::string_view> allowed) {
  require_map(map, file, section);
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    const YAML::Node& k = kv.first;
    if (!k.IsScalar()) fail(k, file, section, "expected a key name, got " + describe(k));
    const std::string& name = k.Scalar();
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
      fail(k, file, key_path(section, name), "duplicate key");
    }
    seen.push_back(name);
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    std::string what = "unknown key";
    if (!section.empty()) what.append(" in ").append(section);
    if (const auto hint = closest(name, allowed)) {
      what.append(" (did you mean '").append(*hint).append("'?)");
    } else {
      what += "; allowed:";
      for (auto a : allowed) what.append(" ").append(a);
    }
    fail(k, file, key_path(section, name), what);
  }
}

std::string key_path(std::string_view section, std::string_view key) {
  if (section.empty()) return std::string(key);
  return std::string(section) + "." + std::string(key);
}

double as_double(const YAML::Node& value, const std::string& file, std::string_view key) {
  if (!value.IsScalar()) fail(value, file, key, "expected a number, got " + describe(value));
  double v = 0.0;
  if (!YAML::convert<double>::decode(value, v)) fail(value, file, key, "expected a number, got " + describe(value));
  if (!std::isfinite(v)) fail(value, file, key, "expected a finite number, got " + describe(value));
  return v;
}

std::int64_t as_int(const YAML::Node& value, const std::string& file, std::string_view key) {
  if (!value.IsScalar()) fail(value, file, key, "expected an integer, got " + describe(value));
  long long v = 0;
  if (!YAML::convert<long long>::decode(value, v)) {
    fail(value, file, key, "expected an integer, got " + describe(value));
  }
  return static_cast<std::int64_t>(v);
}

bool as_bool(const YAML::Node& value, const std::string& file, std::string_view key) {
  bool v = false;
  if (!value.IsScalar() || !YAML::convert<bool>::decode(value, v)) {
    fail(value, file, key, "expected true or false, got " + describe(value));
  }
  return v;
}

std::string as_string(const YAML::Node& value, const std::string& file, std::string_view key) {
  if (!value.IsScalar()) fail(value, file, key, "expected a string, got " + describe(value));
  return value.Scalar();
}

std::vector<double> as_doubles(const YAML::Node& value, const std::string& file, std::string_view key,
                               std::optional<std::size_t> size) {
  if (!value.IsSequence()) {
    fail(value, file, key,
         "expected a sequence of " + (size ? std::to_string(*size) + " " : std::string()) + "numbers, got " +
             describe(value));
  }
  if (size && value.size() != *size) {
    fail(value, file, key, "expected " + std::to_string(*size) + " numbers, got " + std::to_string(value.size()));
  }
  std::vector<double> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.push_back(as_double(value[i], file, std::string(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

YAML::Node required(const YAML::Node& map, const std::string& file, std::string_view section, std::string_view key) {
  require_map(map, file, section);
  const YAML::Node v = map[std::string(key)];
  if (!v.IsDefined()) fail(map, file, key_path(section, key), "required key is missing");
  return v;
}

double required_double(const YAML::Node& map, const std::string& file, std::string_view section, std::string_view key) {
  return as_double(required(map, file, section, key), file, key_path(section, key));
}

std::int64_t required_int(const YAML::Node& map, const std::string& file, std::string_view section,
                          std::string_view key) {
  return as_int(required(map, file, section, key), file, key_path(section, key));
}

std::string required_string(const YAML::Node& map, const std::string& file, std::string_view section,
                            std::string_view key) {
  return as_string(required(map, file, section, key), file, key_path(section, key));
}

std::optional<double> optional_double(const YAML::Node& map, const std::string& file, std::string_view section,
                                      std::string_view key) {
  require_map(map, file, section);
  const YAML::Node v = map[std::string(key)];
  if (!v.IsDefined()) return std::nullopt;
  return as_double(v, file, key_path(section, key));
}

std::optional<std::int64_t> optional_int(const YAML::Node& map, const std::string& file, std::string_view section,
                                         std::string_view key) {
  require_map(map, file, section);
  const YAML::Node v = map[std::string(key)];
  if (!v.IsDefined()) return std::nullopt;
  return as_int(v, file, key_path(section, key));
}

std::optional<bool> optional_bool(const YAML::Node& map, const std::string& file, std::string_view section,
                                  std::string_view key) {
  require_map(map, file, section);
  const YAML::Node v = map[std::string(key)];
  if (!v.IsDefined()) return std::nullopt;
  return as_bool(v, file, key_path(section, key));
}

std::optional<std::string> optional_string(const YAML::Node& map, const std::string& file, std::string_view section,
                                           std::string_view key) {
  require_map(map, file, section);
  const YAML::Node v = map[std::string(key)];
  if (!v.IsDefined()) return std::nullopt;
  return as_string(v, file, key_path(section, key));
}

double require_positive(double v, const YAML::Node& at, const std::string& file, std::string_view key) {
  if (!(v > 0.0)) fail(at, file, key, "expected a value > 0, got " + format_double(v));
  return v;
}

double require_non_negative(double v, const YAML::Node& at, const std::string& file, std::string_view key) {
  if (!(v >= 0.0)) fail(at, file, key, "expected a value >= 0, got " + format_double(v));
  return v;
}

double require_within(double v, double lo, double hi, std::string_view unit, const YAML::Node& at,
                      const std::string& file, std::string_view key) {
  if (!(v >= lo && v <= hi)) {
    const std::string u = unit.empty() ? std::string() : " " + std::string(unit);
    fail(at, file, key,
         "expected a value in [" + format_double(lo) + ", " + format_double(hi) + "]" + u +
             " (the documented bound, README \"Bounds\"), got " + format_double(v));
  }
  return v;
}

double optional_seconds(const YAML::Node& map, const std::string& file, std::string_view section, const char* key,
                        double fallback, bool zero_allowed) {
  const auto v = optional_double(map, file, section, key);
  if (!v) return fallback;
  const std::string k = key_path(section, key);
  if (!zero_allowed) require_positive(*v, map[key], file, k);
  return require_within(*v, 0.0, bounds::kMaxTimeout, "s", map[key], file, k);
}

std::filesystem::path resolve_path(const std::filesystem::path& config_file, const std::string& value) {
  const std::filesystem::path p(value);
  if (p.is_absolute()) return p;
  return config_file.parent_path() / p;
}

}  // namespace rotrax::config
