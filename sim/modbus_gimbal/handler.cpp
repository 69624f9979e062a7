// The simulated gimbal's request handling: addressing (unit id, MBAP protocol identifier), the
// faults that act on the wire (exception, no reply, slow reply, bad CRC), the exception checks
// in the specification's order, the one write path, and the reply.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <thread>

#include "request.hpp"
#include "server.hpp"

namespace rotrax::sim {

namespace {

// An exception reply: the request's function code + 0x80 (Modbus Application Protocol V1.1b3,
// 7). libmodbus adds 0x80 in 8 bits, so a request with a code of 0x80 or more (reserved for
// exception replies, 4.1) would come back as code - 0x80, another function; here its reply carries
// the request's own code (code | 0x80), through a copy of the request with the high bit cleared.
void reply_exception(modbus_t* ctx, const std::uint8_t* req, int len, int h, unsigned code) {
  if ((req[h] & 0x80) == 0) {
    modbus_reply_exception(ctx, req, code);
    return;
  }
  std::array<std::uint8_t, MODBUS_MAX_ADU_LENGTH> copy{};
  std::copy(req, req + std::min<int>(len, static_cast<int>(copy.size())), copy.begin());
  copy[static_cast<std::size_t>(h)] = static_cast<std::uint8_t>(req[h] & 0x7F);
  modbus_reply_exception(ctx, copy.data(), code);
}

}  // namespace

void ModbusGimbal::handle(int fd, const std::uint8_t* req, int len) {
  Server& s = *srv_;
  const int h = modbus_get_header_length(s.ctx);     // rtu: address; tcp: MBAP header
  const int pdu_len = len - h - (opt_.rtu ? 2 : 0);  // an RTU frame ends in its CRC
  if (pdu_len < 1) return;
  const int unit = req[h - 1];
  bool reply = true;
  if (opt_.rtu) {
    // Serial line: our address, or the broadcast address 0 (executed, never answered).
    if (unit != opt_.unit_id && unit != 0) {
      std::lock_guard lock(mutex_);
      ++ignored_;
      return;
    }
    reply = unit != 0;
  } else {
    const bool modbus_protocol = req[2] == 0 && req[3] == 0;
    if (!modbus_protocol || (unit != opt_.unit_id && unit != 0xFF && unit != 0)) {
      std::lock_guard lock(mutex_);
      ++ignored_;
      return;
    }
  }
  const Request rq = decode_request({req + h, static_cast<std::size_t>(pdu_len)});
  if (!reply && (rq.exception != 0 || rq.read.count > 0)) return;  // a broadcast only writes
  // A write that only touches the sim-only fault registers is always served, so a fault can be
  // cleared the way it was injected.
  const bool fault_control = rq.exception == 0 && rq.read.count == 0 && rq.write.count > 0 &&
                             rq.write.start >= kFaultRegister &&
                             rq.write.start + rq.write.count <= kFaultParamRegister + 1;
  GimbalFault f;
  std::uint16_t param;
  {
    std::lock_guard lock(mutex_);
    ++requests_;
    if (fault_pending_ && requests_ > opt_.fault_after) {
      set_fault(opt_.fault, opt_.fault_param);
      fault_pending_ = false;
    }
    f = fault_control ? GimbalFault::none : fault_;
    param = fault_param_;
  }
  modbus_set_socket(s.ctx, fd);
  switch (f) {
    case GimbalFault::exception:
      if (reply) {
        reply_exception(s.ctx, req, len, h,
                        param != 0 ? param : static_cast<unsigned>(MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE));
      }
      return;
    case GimbalFault::no_reply:
    case GimbalFault::disconnect:  // the serve loop drops the connections
      return;
    case GimbalFault::slow_reply:
      std::this_thread::sleep_for(std::chrono::milliseconds(param != 0 ? param : 50));
      break;
    default: break;
  }

  std::lock_guard lock(mutex_);
  std::uint8_t exception = rq.exception;
  if (exception == 0 && rq.read.count > 0 && rq.read.start + rq.read.count > kRegisters) {
    exception = kIllegalDataAddress;  // checked before the write: a refused FC23 changes nothing
  }
  if (exception == 0 && rq.write.count > 0) {
    // Every write function (FC06, FC16, FC22, FC23) goes through the one write path, before the
    // reply: an FC23 reads the state its write produced.
    std::array<std::uint16_t, 123> values{};
    const std::uint32_t n = std::min<std::uint32_t>(rq.write.count, values.size());
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t at = rq.write.start + i;
      values[i] = rq.value(i, at < kRegisters ? s.map->tab_registers[at] : 0);
    }
    exception = write_registers(rq.write.start, {values.data(), n});
  }
  if (!reply) return;
  if (exception != 0) {
    reply_exception(s.ctx, req, len, h, exception);
    return;
  }
  // modbus_reply() formats the normal response from the mapping. For a write it stores the same
  // values again (FC22's mask is idempotent: applied to its own result it gives that result).
  if (f == GimbalFault::bad_crc && opt_.rtu) {
    // Let libmodbus build the reply into the pipe, flip the CRC, send that.
    modbus_set_socket(s.ctx, s.capture[1]);
    modbus_reply(s.ctx, req, len, s.map);
    modbus_set_socket(s.ctx, fd);
    std::uint8_t buf[MODBUS_RTU_MAX_ADU_LENGTH];
    const ssize_t n = ::read(s.capture[0], buf, sizeof buf);
    if (n > 0) {
      buf[n - 1] ^= 0xFF;
      (void)!::write(fd, buf, static_cast<std::size_t>(n));
    }
    return;
  }
  modbus_reply(s.ctx, req, len, s.map);
}

}  // namespace rotrax::sim
