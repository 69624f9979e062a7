#include "rotrax/can/canopen.hpp"

#include <cmath>

namespace rotrax::can::canopen {
namespace {

void put_u16(Frame& f, std::size_t at, std::uint16_t v) noexcept {
  f.data[at] = static_cast<std::uint8_t>(v);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(Frame& f, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const Frame& f, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
std::uint32_t get_u32(const Frame& f, std::size_t at) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}
Frame make(std::uint32_t id, std::uint8_t len) noexcept {
  Frame f;
  f.id = id;
  f.len = len;
  return f;
}
bool plain(const Frame& f) noexcept { return !f.error && !f.extended && !f.rtr; }

Frame sdo_frame(std::uint32_t id, std::uint8_t command, ObjectAddress at, std::uint32_t value) noexcept {
  Frame f = make(id, 8);
  f.data[0] = command;
  put_u16(f, 1, at.index);
  f.data[3] = at.sub;
  put_u32(f, 4, value);
  return f;
}
std::uint32_t truncate(std::uint32_t value, std::uint8_t size) noexcept {
  return size >= 4 ? value : value & ((1u << (8 * size)) - 1u);
}
// Expedited transfer with size indicated: n = 4 - size unused bytes in bits 3..2, e = 1, s = 1.
std::uint8_t expedited(std::uint8_t specifier, std::uint8_t size) noexcept {
  return static_cast<std::uint8_t>((specifier << 5) | ((4 - size) << 2) | 0x3);
}

}  // namespace

Frame nmt(NmtCommand command, std::uint8_t node) noexcept {
  Frame f = make(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

std::optional<NmtRequest> decode_nmt(const Frame& f) noexcept {
  if (!plain(f) || f.id != kNmtId || f.len != 2) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82: return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default: return std::nullopt;
  }
}

Frame sync() noexcept { return make(kSyncId, 0); }
bool is_sync(const Frame& f) noexcept { return plain(f) && f.id == kSyncId && f.len == 0; }

std::string_view to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::boot_up: return "boot-up";
    case NmtState::stopped: return "stopped";
    case NmtState::operational: return "operational";
    case NmtState::pre_operational: return "pre-operational";
  }
  return "unknown";
}

Frame heartbeat(std::uint8_t node, NmtState state) noexcept {
  Frame f = make(heartbeat_id(node), 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const Frame& f) noexcept {
  if (!plain(f) || f.len != 1 || f.id <= 0x700 || f.id > 0x77F) return std::nullopt;
  // Bit 7 is the toggle bit of node guarding; heartbeat messages carry it clear.
  switch (f.data[0]) {
    case 0x00:
    case 0x04:
    case 0x05:
    case 0x7F: return Heartbeat{static_cast<std::uint8_t>(f.id - 0x700), static_cast<NmtState>(f.data[0])};
    default: return std::nullopt;
  }
}

Frame emcy(const Emcy& e) noexcept {
  Frame f = make(emcy_id(e.node), 8);
  put_u16(f, 0, e.code);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

std::optional<Emcy> decode_emcy(const Frame& f) noexcept {
  if (!plain(f) || f.len != 8 || f.id <= 0x080 || f.id > 0x0FF) return std::nullopt;
  Emcy e;
  e.node = static_cast<std::uint8_t>(f.id - 0x080);
  e.code = get_u16(f, 0);
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) e.manufacturer[i] = f.data[3 + i];
  return e;
}

std::string_view emcy_class(std::uint16_t code) noexcept {
  if (code == 0x0000) return "error reset or no error";
  switch (code >> 8) {
    case 0x10: return "generic error";
    case 0x20:
    case 0x21:
    case 0x22:
    case 0x23: return "current";
    case 0x30:
    case 0x31:
    case 0x32:
    case 0x33: return "voltage";
    case 0x40:
    case 0x41:
    case 0x42: return "temperature";
    case 0x50: return "device hardware";
    case 0x60:
    case 0x61:
    case 0x62:
    case 0x63: return "device software";
    case 0x70: return "additional modules";
    case 0x80:
    case 0x81:
    case 0x82:
    case 0x83:
    case 0x84:
    case 0x85:
    case 0x86: return code == 0x8611 ? "following error" : "monitoring";
    case 0x90: return "external error";
    case 0xF0: return "additional functions";
    case 0xFF: return "device specific";
    default: return "unknown class";
  }
}

Frame sdo_download(std::uint8_t node, ObjectAddress at, std::uint32_t value, std::uint8_t size) noexcept {
  if (size < 1 || size > 4) size = 4;
  return sdo_frame(sdo_request_id(node), expedited(1, size), at, truncate(value, size));
}
Frame sdo_upload(std::uint8_t node, ObjectAddress at) noexcept { return sdo_frame(sdo_request_id(node), 0x40, at, 0); }
Frame sdo_download_ack(std::uint8_t node, ObjectAddress at) noexcept {
  return sdo_frame(sdo_response_id(node), 0x60, at, 0);
}
Frame sdo_upload_reply(std::uint8_t node, ObjectAddress at, std::uint32_t value, std::uint8_t size) noexcept {
  if (size < 1 || size > 4) size = 4;
  return sdo_frame(sdo_response_id(node), expedited(2, size), at, truncate(value, size));
}
Frame sdo_abort(std::uint8_t node, ObjectAddress at, std::uint32_t code, bool from_server) noexcept {
  return sdo_frame(from_server ? sdo_response_id(node) : sdo_request_id(node), 0x80, at, code);
}

std::optional<SdoMessage> decode_sdo(const Frame& f) noexcept {
  if (!plain(f) || f.len != 8) return std::nullopt;
  const bool request = f.id > 0x600 && f.id <= 0x67F;
  const bool response = f.id > 0x580 && f.id <= 0x5FF;
  if (!request && !response) return std::nullopt;
  SdoMessage m{};
  m.node = static_cast<std::uint8_t>(f.id - (request ? 0x600 : 0x580));
  m.at = {get_u16(f, 1), f.data[3]};
  const std::uint8_t cmd = f.data[0];
  const int specifier = cmd >> 5;
  const bool is_expedited = (cmd & 0x2) != 0;
  const bool size_indicated = (cmd & 0x1) != 0;
  const std::uint8_t size = size_indicated ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 0x3)) : 4;
  if (specifier == 4) {  // abort, either direction
    m.kind = SdoKind::abort;
    m.value = get_u32(f, 4);
    return m;
  }
  if (request && specifier == 1 && is_expedited) {
    m.kind = SdoKind::download;
  } else if (request && specifier == 2) {
    m.kind = SdoKind::upload;
    return m;
  } else if (response && specifier == 3) {
    m.kind = SdoKind::download_ack;
    return m;
  } else if (response && specifier == 2 && is_expedited) {
    m.kind = SdoKind::upload_reply;
  } else {
    return std::nullopt;  // segmented / block transfers are not used by rotrax
  }
  m.size = size;
  m.value = truncate(get_u32(f, 4), size);
  return m;
}

std::string_view abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case abort_code::toggle_bit: return "toggle bit not alternated";
    case abort_code::timeout: return "SDO protocol timed out";
    case abort_code::bad_command: return "client/server command specifier not valid or unknown";
    case abort_code::unsupported_access: return "unsupported access to an object";
    case abort_code::write_only: return "attempt to read a write only object";
    case abort_code::read_only: return "attempt to write a read only object";
    case abort_code::no_object: return "object does not exist in the object dictionary";
    case abort_code::cannot_map: return "object cannot be mapped to the PDO";
    case abort_code::pdo_too_long: return "the number and length of the objects to be mapped would exceed PDO length";
    case abort_code::length_mismatch: return "data type does not match, length of service parameter does not match";
    case abort_code::no_sub_index: return "sub-index does not exist";
    case abort_code::value_range: return "invalid value for parameter";
    case abort_code::general: return "general error";
    case abort_code::device_state: return "data cannot be transferred or stored because of the present device state";
    default: return "unknown abort code";
  }
}

Frame rpdo1(std::uint8_t node, CommandPdo c) noexcept {
  Frame f = make(rpdo_id(1, node), 6);
  put_u16(f, 0, c.controlword);
  put_u32(f, 2, static_cast<std::uint32_t>(c.target));
  return f;
}
Frame rpdo2(std::uint8_t node, std::int32_t velocity_offset) noexcept {
  Frame f = make(rpdo_id(2, node), 4);
  put_u32(f, 0, static_cast<std::uint32_t>(velocity_offset));
  return f;
}
Frame tpdo1(std::uint8_t node, StatusPdo s) noexcept {
  Frame f = make(tpdo_id(1, node), 6);
  put_u16(f, 0, s.statusword);
  put_u32(f, 2, static_cast<std::uint32_t>(s.position));
  return f;
}
Frame tpdo2(std::uint8_t node, std::int32_t velocity) noexcept {
  Frame f = make(tpdo_id(2, node), 4);
  put_u32(f, 0, static_cast<std::uint32_t>(velocity));
  return f;
}
std::optional<CommandPdo> decode_rpdo1(const Frame& f, std::uint8_t node) noexcept {
  if (!plain(f) || f.id != rpdo_id(1, node) || f.len != 6) return std::nullopt;
  return CommandPdo{get_u16(f, 0), static_cast<std::int32_t>(get_u32(f, 2))};
}
std::optional<std::int32_t> decode_rpdo2(const Frame& f, std::uint8_t node) noexcept {
  if (!plain(f) || f.id != rpdo_id(2, node) || f.len != 4) return std::nullopt;
  return static_cast<std::int32_t>(get_u32(f, 0));
}
std::optional<StatusPdo> decode_tpdo1(const Frame& f, std::uint8_t node) noexcept {
  if (!plain(f) || f.id != tpdo_id(1, node) || f.len != 6) return std::nullopt;
  return StatusPdo{get_u16(f, 0), static_cast<std::int32_t>(get_u32(f, 2))};
}
std::optional<std::int32_t> decode_tpdo2(const Frame& f, std::uint8_t node) noexcept {
  if (!plain(f) || f.id != tpdo_id(2, node) || f.len != 4) return std::nullopt;
  return static_cast<std::int32_t>(get_u32(f, 0));
}

std::optional<InterpolationPeriod> interpolation_period(double period_s) noexcept {
  if (!(period_s > 0.0) || !std::isfinite(period_s)) return std::nullopt;
  // Largest exponent first gives the smallest mantissa: 1 ms -> 1 x 10^-3, 2.5 ms -> 25 x 10^-4.
  for (int e = 0; e >= -6; --e) {
    const double m = period_s / std::pow(10.0, e);
    const double r = std::round(m);
    if (r >= 1.0 && r <= 255.0 && std::abs(r * std::pow(10.0, e) - period_s) < 1e-9) {
      return InterpolationPeriod{static_cast<std::uint8_t>(r), static_cast<std::int8_t>(e)};
    }
  }
  return std::nullopt;
}

double seconds(InterpolationPeriod p) noexcept { return p.mantissa * std::pow(10.0, p.exponent); }

}  // namespace rotrax::can::canopen
