// CANopen (CiA 301) frame codec as pure functions: NMT, SYNC, heartbeat, EMCY, expedited SDO
// (client and server side, abort codes) and the process-data layouts rotrax maps for a CiA 402
// drive in cyclic synchronous position mode. All multi-byte values are little-endian (CiA 301).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "rotrax/can/frame.hpp"

namespace rotrax::can::canopen {

// ---- COB-IDs (predefined connection set) ----
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
[[nodiscard]] constexpr std::uint32_t emcy_id(std::uint8_t node) noexcept { return 0x080u + node; }
// PDO n = 1..4
[[nodiscard]] constexpr std::uint32_t tpdo_id(int n, std::uint8_t node) noexcept {
  return 0x080u + 0x100u * static_cast<std::uint32_t>(n) + node;
}
[[nodiscard]] constexpr std::uint32_t rpdo_id(int n, std::uint8_t node) noexcept {
  return 0x100u + 0x100u * static_cast<std::uint32_t>(n) + node;
}
[[nodiscard]] constexpr std::uint32_t sdo_response_id(std::uint8_t node) noexcept { return 0x580u + node; }
[[nodiscard]] constexpr std::uint32_t sdo_request_id(std::uint8_t node) noexcept { return 0x600u + node; }
[[nodiscard]] constexpr std::uint32_t heartbeat_id(std::uint8_t node) noexcept { return 0x700u + node; }
// Valid node ids are 1..127.
[[nodiscard]] constexpr bool valid_node(int node) noexcept { return node >= 1 && node <= 127; }

// ---- NMT ----
enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};
[[nodiscard]] Frame nmt(NmtCommand command, std::uint8_t node) noexcept;  // node 0 = all nodes
struct NmtRequest {
  NmtCommand command;
  std::uint8_t node;
};
[[nodiscard]] std::optional<NmtRequest> decode_nmt(const Frame& f) noexcept;

// ---- SYNC (no counter) ----
[[nodiscard]] Frame sync() noexcept;
[[nodiscard]] bool is_sync(const Frame& f) noexcept;

// ---- Heartbeat / boot-up ----
enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};
[[nodiscard]] std::string_view to_string(NmtState s) noexcept;
[[nodiscard]] Frame heartbeat(std::uint8_t node, NmtState state) noexcept;
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
// nullopt unless a 1-byte frame on 0x701..0x77F with a known state.
[[nodiscard]] std::optional<Heartbeat> decode_heartbeat(const Frame& f) noexcept;

// ---- EMCY ----
struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t code = 0;  // 0x0000 = error reset / no error
  std::uint8_t error_register = 0;
  std::uint8_t manufacturer[5]{};
};
[[nodiscard]] Frame emcy(const Emcy& e) noexcept;
// nullopt unless an 8-byte frame on 0x081..0x0FF.
[[nodiscard]] std::optional<Emcy> decode_emcy(const Frame& f) noexcept;
// A short description of the error code's class (CiA 301 table 21), e.g. "current".
[[nodiscard]] std::string_view emcy_class(std::uint16_t code) noexcept;

// ---- Expedited SDO ----
struct ObjectAddress {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  friend constexpr bool operator==(ObjectAddress, ObjectAddress) = default;
};
// Client -> server.
[[nodiscard]] Frame sdo_download(std::uint8_t node, ObjectAddress at, std::uint32_t value, std::uint8_t size) noexcept;
[[nodiscard]] Frame sdo_upload(std::uint8_t node, ObjectAddress at) noexcept;
// Server -> client.
[[nodiscard]] Frame sdo_download_ack(std::uint8_t node, ObjectAddress at) noexcept;
[[nodiscard]] Frame sdo_upload_reply(std::uint8_t node, ObjectAddress at, std::uint32_t value,
                                     std::uint8_t size) noexcept;
// Either side: abort transfer. `from_server` picks the COB-ID (0x580+ or 0x600+).
[[nodiscard]] Frame sdo_abort(std::uint8_t node, ObjectAddress at, std::uint32_t code, bool from_server) noexcept;

enum class SdoKind : std::uint8_t { download, upload, download_ack, upload_reply, abort };
struct SdoMessage {
  SdoKind kind;
  std::uint8_t node;
  ObjectAddress at;
  std::uint32_t value = 0;  // download / upload_reply data (zero-extended), abort code
  std::uint8_t size = 0;    // data bytes 1..4 (4 when the sender did not indicate it)
};
// Decodes a request (0x600+node) or response (0x580+node). nullopt for other ids, a DLC other
// than 8, segmented or block transfers and unknown command specifiers.
[[nodiscard]] std::optional<SdoMessage> decode_sdo(const Frame& f) noexcept;

// SDO abort codes (CiA 301 table 22) that rotrax uses or reports by name.
namespace abort_code {
inline constexpr std::uint32_t toggle_bit = 0x05030000;
inline constexpr std::uint32_t timeout = 0x05040000;
inline constexpr std::uint32_t bad_command = 0x05040001;
inline constexpr std::uint32_t unsupported_access = 0x06010000;
inline constexpr std::uint32_t write_only = 0x06010001;
inline constexpr std::uint32_t read_only = 0x06010002;
inline constexpr std::uint32_t no_object = 0x06020000;
inline constexpr std::uint32_t cannot_map = 0x06040041;
inline constexpr std::uint32_t pdo_too_long = 0x06040042;
inline constexpr std::uint32_t length_mismatch = 0x06070010;
inline constexpr std::uint32_t no_sub_index = 0x06090011;
inline constexpr std::uint32_t value_range = 0x06090030;
inline constexpr std::uint32_t general = 0x08000000;
inline constexpr std::uint32_t device_state = 0x08000022;
}  // namespace abort_code
// The CiA 301 text of an abort code ("object does not exist in the object dictionary"), or
// "unknown abort code".
[[nodiscard]] std::string_view abort_text(std::uint32_t code) noexcept;

// ---- Process data: the CSP layout rotrax maps (PDO n = 1 and 2) ----
// RPDO1: controlword 0x6040 (u16) + target position 0x607A (i32)          6 bytes
// RPDO2: velocity offset 0x60B1 (i32)                                     4 bytes (optional)
// TPDO1: statusword 0x6041 (u16) + position actual value 0x6064 (i32)     6 bytes
// TPDO2: velocity actual value 0x606C (i32)                               4 bytes (optional)
struct CommandPdo {
  std::uint16_t controlword = 0;
  std::int32_t target = 0;  // [counts]
};
struct StatusPdo {
  std::uint16_t statusword = 0;
  std::int32_t position = 0;  // [counts]
};
[[nodiscard]] Frame rpdo1(std::uint8_t node, CommandPdo c) noexcept;
[[nodiscard]] Frame rpdo2(std::uint8_t node, std::int32_t velocity_offset) noexcept;
[[nodiscard]] Frame tpdo1(std::uint8_t node, StatusPdo s) noexcept;
[[nodiscard]] Frame tpdo2(std::uint8_t node, std::int32_t velocity) noexcept;
// nullopt unless the id and DLC match exactly.
[[nodiscard]] std::optional<CommandPdo> decode_rpdo1(const Frame& f, std::uint8_t node) noexcept;
[[nodiscard]] std::optional<std::int32_t> decode_rpdo2(const Frame& f, std::uint8_t node) noexcept;
[[nodiscard]] std::optional<StatusPdo> decode_tpdo1(const Frame& f, std::uint8_t node) noexcept;
[[nodiscard]] std::optional<std::int32_t> decode_tpdo2(const Frame& f, std::uint8_t node) noexcept;

// A PDO mapping entry (index << 16 | sub << 8 | bit length), CiA 301 0x1600.. / 0x1A00...
[[nodiscard]] constexpr std::uint32_t mapping_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

// Interpolation time period 0x60C2 (CiA 402): period = mantissa * 10^exponent [s], mantissa
// 1..255, exponent -128..63. nullopt when no exponent in [-6, 0] represents `period_s` exactly
// (to 1 ns).
struct InterpolationPeriod {
  std::uint8_t mantissa;
  std::int8_t exponent;
};
[[nodiscard]] std::optional<InterpolationPeriod> interpolation_period(double period_s) noexcept;
[[nodiscard]] double seconds(InterpolationPeriod p) noexcept;

}  // namespace rotrax::can::canopen
