// The `backend: {type: modbus, ...}` section: link (tcp or rtu), register map, per-axis scaling,
// transaction style, fault detection and reconnect policy. See config/modbus_sim_gimbal.yaml.
#include <array>
#include <stdexcept>
#include <utility>

#include "backend_registry.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/modbus/backend.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

using modbus::ModbusConfig;

template <typename T, std::size_t N>
T pick(const std::array<std::pair<std::string_view, T>, N>& table, const YAML::Node& map, const std::string& file,
       const std::string& key, T fallback) {
  const YAML::Node node = map[key];
  if (!node.IsDefined()) return fallback;
  const std::string name = as_string(node, file, "backend." + key);
  std::string allowed;
  for (const auto& [n, value] : table) {
    if (n == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(n);
  }
  fail(node, file, "backend." + key, "expected one of " + allowed + ", got '" + name + "'");
}

std::int64_t int_in(const YAML::Node& map, const std::string& file, const std::string& section, const char* key,
                    std::int64_t lo, std::int64_t hi, std::int64_t fallback) {
  const auto v = optional_int(map, file, section, key);
  if (!v) return fallback;
  if (*v < lo || *v > hi) {
    fail(map[key], file, key_path(section, key),
         "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + map[key].Scalar());
  }
  return *v;
}

double non_negative(const YAML::Node& map, const std::string& file, const std::string& section, const char* key,
                    double fallback) {
  const auto v = optional_double(map, file, section, key);
  return v ? require_non_negative(*v, map[key], file, key_path(section, key)) : fallback;
}

void parse_registers(const YAML::Node& node, const std::string& file, modbus::RegisterMap& m) {
  if (!node.IsDefined()) return;
  const std::string s = "backend.registers";
  require_map(node, file, s);
  check_keys(node, file, s,
             {"base", "controlword", "mode", "sequence", "watchdog", "axis_command", "statusword", "mode_display",
              "echo", "error_code", "axis_feedback"});
  const std::pair<const char*, std::uint32_t*> fields[] = {{"base", &m.base},
                                                           {"controlword", &m.controlword},
                                                           {"mode", &m.mode},
                                                           {"sequence", &m.sequence},
                                                           {"watchdog", &m.watchdog},
                                                           {"axis_command", &m.axis_command},
                                                           {"statusword", &m.statusword},
                                                           {"mode_display", &m.mode_display},
                                                           {"echo", &m.echo},
                                                           {"error_code", &m.error_code},
                                                           {"axis_feedback", &m.axis_feedback}};
  for (const auto& [key, field] : fields)
    *field = static_cast<std::uint32_t>(int_in(node, file, s, key, 0, 0x1FFFF, *field));
}

std::vector<modbus::AxisScaling> parse_axes(const YAML::Node& node, const std::string& file) {
  std::vector<modbus::AxisScaling> axes;
  if (!node.IsDefined()) return axes;
  require_sequence(node, file, "backend.axes");
  if (node.size() == 0 || node.size() > kMaxAxes) {
    fail(node, file, "backend.axes", "expected 1 to " + std::to_string(kMaxAxes) + " axes");
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string s = "backend.axes[" + std::to_string(i) + "]";
    const YAML::Node a = node[i];
    require_map(a, file, s);
    check_keys(a, file, s, {"scale", "velocity_scale", "offset", "sign"});
    modbus::AxisScaling x;
    auto nonzero = [&](const char* key, double fallback) {
      const auto v = optional_double(a, file, s, key);
      if (v && *v == 0.0) fail(a[key], file, key_path(s, key), "expected a non-zero scale [counts/unit]");
      return v.value_or(fallback);
    };
    x.scale = nonzero("scale", x.scale);
    x.velocity_scale = nonzero("velocity_scale", x.velocity_scale);
    x.offset = optional_double(a, file, s, "offset").value_or(0.0);
    x.sign = optional_double(a, file, s, "sign").value_or(1.0);
    if (x.sign != 1.0 && x.sign != -1.0)
      fail(a["sign"], file, s + ".sign", "expected 1 or -1, got " + a["sign"].Scalar());
    axes.push_back(x);
  }
  return axes;
}

}  // namespace

BackendFactory parse_modbus_backend(const YAML::Node& backend, const std::string& file) {
  const std::string s = "backend";
  check_keys(backend, file, s,
             {"type",
              "stream",
              "transport",
              "host",
              "port",
              "device",
              "baud",
              "parity",
              "data_bits",
              "stop_bits",
              "unit_id",
              "word_order",
              "write_and_read",
              "feedback_function",
              "response_timeout_s",
              "turnaround_s",
              "watchdog_ms",
              "stall_cycles",
              "frozen_time_s",
              "frozen_tolerance",
              "timeouts_before_disconnect",
              "reconnect_initial_s",
              "reconnect_max_s",
              "resume_after_reconnect",
              "registers",
              "axes"});
  ModbusConfig c;
  constexpr std::array<std::pair<std::string_view, modbus::Transport>, 2> transports{
      {{"tcp", modbus::Transport::tcp}, {"rtu", modbus::Transport::rtu}}};
  c.transport = pick(transports, backend, file, "transport", c.transport);
  if (c.transport == modbus::Transport::tcp) {
    for (const char* k : {"device", "baud", "parity", "data_bits", "stop_bits", "turnaround_s"}) {
      if (backend[k].IsDefined()) fail(backend[k], file, key_path(s, k), "is for transport: rtu (this one is tcp)");
    }
    c.host = optional_string(backend, file, s, "host").value_or(c.host);
    c.port = static_cast<std::uint16_t>(int_in(backend, file, s, "port", 1, 65535, c.port));
  } else {
    for (const char* k : {"host", "port"}) {
      if (backend[k].IsDefined()) fail(backend[k], file, key_path(s, k), "is for transport: tcp (this one is rtu)");
    }
    c.device = required_string(backend, file, s, "device");
    c.serial.baud = static_cast<std::uint32_t>(int_in(backend, file, s, "baud", 300, 4'000'000, c.serial.baud));
    constexpr std::array<std::pair<std::string_view, char>, 3> parities{{{"none", 'N'}, {"even", 'E'}, {"odd", 'O'}}};
    c.serial.parity = pick(parities, backend, file, "parity", c.serial.parity);
    c.serial.data_bits = static_cast<std::uint8_t>(int_in(backend, file, s, "data_bits", 7, 8, c.serial.data_bits));
    c.serial.stop_bits = static_cast<std::uint8_t>(int_in(backend, file, s, "stop_bits", 1, 2, c.serial.stop_bits));
    c.turnaround_s = optional_seconds(backend, file, s, "turnaround_s", c.turnaround_s, true);
  }
  c.unit_id = static_cast<int>(int_in(backend, file, s, "unit_id", 1, 247, c.unit_id));
  constexpr std::array<std::pair<std::string_view, modbus::WordOrder>, 2> orders{
      {{"high_first", modbus::WordOrder::high_first}, {"low_first", modbus::WordOrder::low_first}}};
  c.word_order = pick(orders, backend, file, "word_order", c.word_order);
  c.write_and_read = optional_bool(backend, file, s, "write_and_read").value_or(c.write_and_read);
  constexpr std::array<std::pair<std::string_view, modbus::FeedbackFunction>, 2> functions{
      {{"holding", modbus::FeedbackFunction::holding}, {"input", modbus::FeedbackFunction::input}}};
  c.feedback = pick(functions, backend, file, "feedback_function", c.feedback);
  c.response_timeout_s = optional_seconds(backend, file, s, "response_timeout_s", c.response_timeout_s, true);
  c.watchdog_ms = static_cast<std::uint16_t>(int_in(backend, file, s, "watchdog_ms", 0, 65535, c.watchdog_ms));
  c.stall_cycles = static_cast<int>(int_in(backend, file, s, "stall_cycles", 0, 1'000'000, c.stall_cycles));
  c.frozen_time_s = optional_seconds(backend, file, s, "frozen_time_s", c.frozen_time_s, true);
  c.frozen_tolerance = non_negative(backend, file, s, "frozen_tolerance", c.frozen_tolerance);
  c.timeouts_before_disconnect = static_cast<int>(
      int_in(backend, file, s, "timeouts_before_disconnect", 0, 1'000'000, c.timeouts_before_disconnect));
  if (const auto v = optional_double(backend, file, s, "reconnect_initial_s")) {
    c.reconnect_initial_s = optional_seconds(backend, file, s, "reconnect_initial_s", c.reconnect_initial_s, false);
  }
  if (const auto v = optional_double(backend, file, s, "reconnect_max_s")) {
    c.reconnect_max_s = optional_seconds(backend, file, s, "reconnect_max_s", c.reconnect_max_s, false);
  }
  c.resume_after_reconnect = optional_bool(backend, file, s, "resume_after_reconnect").value_or(false);
  parse_registers(backend["registers"], file, c.map);
  c.axes = parse_axes(backend["axes"], file);
  // Everything else the section alone decides, checked by the one validate() the backend's
  // constructor runs too; its key names the node for file:line:column.
  try {
    modbus::validate(c);
  } catch (const modbus::ModbusConfigError& e) {
    const std::string& key = e.key();
    YAML::Node at = backend;
    if (key.rfind("axes[", 0) == 0) {
      const std::size_t i = std::stoul(key.substr(5));
      const std::string field = key.substr(key.find('.') + 1);
      at = backend["axes"][i][field].IsDefined() ? backend["axes"][i][field] : backend["axes"][i];
    } else if (backend[key].IsDefined()) {
      at = backend[key];
    }
    fail(at, file, "backend." + key, e.message());
  }
  return [c] { return std::make_unique<modbus::ModbusBackend>(c); };
}

}  // namespace rotrax::config
