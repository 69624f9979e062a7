// A simulated Modbus gimbal: a libmodbus server with the default register map of
// rotrax/modbus/register_map.hpp and one servo model per axis, over TCP (127.0.0.1 by default)
// or RTU on a pseudo-terminal. It applies targets, echoes the command sequence, fills the
// feedback block (holding and input registers alike), clamps targets to its limits and trips
// its watchdog. Faults are injected on command (inject(), or by writing the sim-only registers
// kFaultRegister / kFaultParamRegister).
//
// Addressing: over RTU the gimbal answers its unit id and executes broadcasts (address 0: writes,
// no reply); frames for other units are ignored and leave the link as it was. Over TCP it answers
// its unit id, 0xFF and 0 (the Implementation Guide V1.0b, 4.4.2.3: a device addressed by its IP
// address needs no unit id, 0xFF is the value to use and 0 is accepted too); requests for other
// unit ids and frames whose MBAP protocol identifier is not 0 are dropped unanswered (the
// connection stays).
//
// Files: gimbal.cpp (construction, lifecycle, server loop), transport.cpp (socket and pty setup,
// framing), request.cpp (request decoding), handler.cpp (request handling and the faults on the
// wire), device_model.cpp (registers, state machine, servo models), faults.cpp (fault names).
//
// Threads: one server thread owns the libmodbus context (used only to format replies); the
// mapping and the model are shared with the callers of snapshot()/inject() under one mutex.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "backend/servo_model.hpp"
#include "rotrax/modbus/register_map.hpp"

namespace rotrax::sim {

enum class GimbalFault : std::uint16_t {
  none = 0,
  exception = 1,         // reply with exception code `param` (default 4, server device failure)
  no_reply = 2,          // read requests, answer nothing
  slow_reply = 3,        // answer `param` ms late (default 50)
  disconnect = 4,        // drop every connection once (tcp), then serve again
  frozen_echo = 5,       // apply commands but stop updating the echoed sequence
  frozen_feedback = 6,   // stop updating the position and velocity registers
  wrong_word_order = 7,  // encode int32 feedback with the other word order
  bad_crc = 8,           // rtu: corrupt the CRC of every reply
};
[[nodiscard]] std::string_view to_string(GimbalFault f) noexcept;
// "exception", "no-reply" / "no_reply", ... ; false for an unknown name.
[[nodiscard]] bool parse_fault(std::string_view name, GimbalFault& out) noexcept;

// Sim-only holding registers outside the default map: writing them injects a fault.
inline constexpr std::uint16_t kFaultRegister = 200;       // GimbalFault value
inline constexpr std::uint16_t kFaultParamRegister = 201;  // its parameter

struct AxisLimits {
  double min = -std::numbers::pi;  // [rad]
  double max = std::numbers::pi;   // [rad]
};

struct GimbalOptions {
  bool rtu = false;
  std::string host = "127.0.0.1";    // tcp: bind address
  std::uint16_t port = 1502;         // tcp: 0 = a free port (see ModbusGimbal::port())
  bool allow_any_interface = false;  // needed for host 0.0.0.0
  std::uint32_t baud = 115200;       // rtu: what the pty pretends (timing is not simulated)
  int unit_id = 1;
  std::size_t axes = 3;
  std::vector<AxisLimits> limits;  // one per axis, or empty for the defaults
  modbus::WordOrder word_order = modbus::WordOrder::high_first;
  ServoParams servo{25.0, 0.002, 6.0, 60.0, 1e-4, 0.0, 1};
  double tick_s = 1e-3;                   // [s] model step
  GimbalFault fault = GimbalFault::none;  // injected after `fault_after` requests
  std::uint16_t fault_param = 0;
  std::uint64_t fault_after = 0;
};

struct GimbalSnapshot {
  std::uint16_t statusword = 0;
  std::uint16_t error_code = 0;
  std::uint16_t echo = 0;
  std::uint16_t controlword = 0;
  std::uint16_t watchdog_ms = 0;
  std::uint16_t limit_flags = 0;
  std::uint64_t requests = 0;
  std::uint64_t commands = 0;     // command-block writes applied
  std::uint64_t connections = 0;  // tcp connections accepted
  std::uint64_t ignored = 0;      // frames not for this device: another unit id, protocol id not 0
  std::uint64_t dropped = 0;      // malformed frames: bad CRC, too short
  GimbalFault fault = GimbalFault::none;
  std::vector<double> target;    // [rad] after clamping
  std::vector<double> position;  // [rad] measured
};

class ModbusGimbal {
 public:
  // Binds the socket or opens the pty; throws std::runtime_error with the reason.
  explicit ModbusGimbal(GimbalOptions options);
  ~ModbusGimbal();
  ModbusGimbal(const ModbusGimbal&) = delete;
  ModbusGimbal& operator=(const ModbusGimbal&) = delete;

  void start();  // serves on a thread of its own
  void stop();   // joins it; idempotent

  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }               // tcp: the bound port
  [[nodiscard]] const std::string& pty_path() const noexcept { return pty_path_; }  // rtu: the client end

  void inject(GimbalFault fault, std::uint16_t param = 0);
  [[nodiscard]] GimbalSnapshot snapshot() const;

 private:
  struct Server;
  void serve();
  void serve_rtu();
  void serve_tcp();
  void handle(int fd, const std::uint8_t* req, int len);  // server thread: one whole ADU
  // The one write path of the device model (FC06, FC16, FC22 and FC23 alike), with lock held:
  // 0, or the exception code (2: beyond the mapping or into the read-only feedback block).
  [[nodiscard]] std::uint8_t write_registers(std::uint32_t start, std::span<const std::uint16_t> values);
  void apply_command();                                // with lock held
  void step_model(double now_s);                       // with lock held
  void publish_feedback();                             // with lock held
  void set_fault(GimbalFault f, std::uint16_t param);  // with lock held

  GimbalOptions opt_;
  modbus::RegisterCodec codec_;    // the configured word order
  modbus::RegisterCodec swapped_;  // the other one (wrong_word_order fault)
  std::unique_ptr<Server> srv_;
  std::uint16_t port_ = 0;
  std::string pty_path_;
  std::thread thread_;
  std::atomic<bool> running_{false};

  mutable std::mutex mutex_;  // guards everything below and the register mapping
  enum class State : std::uint8_t { disabled, following, holding, fault };
  State state_ = State::disabled;
  std::vector<ServoModel> servo_;
  std::vector<double> target_;
  std::uint16_t echo_ = 0, mode_ = 0, error_ = 0, limit_flags_ = 0, controlword_ = 0, watchdog_ms_ = 0;
  double last_command_s_ = 0.0, model_time_s_ = 0.0;
  std::uint64_t requests_ = 0, commands_ = 0, connections_ = 0, ignored_ = 0, dropped_ = 0;
  GimbalFault fault_ = GimbalFault::none;
  std::uint16_t fault_param_ = 0;
  bool fault_pending_ = false;       // opt_.fault waits for opt_.fault_after requests
  modbus::DeviceState published_{};  // what the feedback block holds
};

}  // namespace rotrax::sim
