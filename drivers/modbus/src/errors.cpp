#include "rotrax/modbus/errors.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <modbus/modbus.h>

namespace rotrax::modbus {

std::string_view exception_name(unsigned code) noexcept {
  switch (code) {
    case MODBUS_EXCEPTION_ILLEGAL_FUNCTION: return "illegal function";
    case MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS: return "illegal data address";
    case MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE: return "illegal data value";
    case MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE: return "server device failure";
    case MODBUS_EXCEPTION_ACKNOWLEDGE: return "acknowledge (still processing)";
    case MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY: return "server device busy";
    case MODBUS_EXCEPTION_NEGATIVE_ACKNOWLEDGE: return "negative acknowledge";
    case MODBUS_EXCEPTION_MEMORY_PARITY: return "memory parity error";
    case MODBUS_EXCEPTION_GATEWAY_PATH: return "gateway path unavailable";
    case MODBUS_EXCEPTION_GATEWAY_TARGET: return "gateway target device failed to respond";
    default: return "unknown exception";
  }
}

unsigned exception_code(int errnum) noexcept {
  if (errnum > MODBUS_ENOBASE && errnum <= EMBXGTAR) return static_cast<unsigned>(errnum - MODBUS_ENOBASE);
  return 0;
}

hal::Status classify_error(int errnum) noexcept {
  if (exception_code(errnum) != 0) return hal::Status::device_fault;
  switch (errnum) {
    case ETIMEDOUT: return hal::Status::timeout;
    case ECONNRESET:
    case ECONNREFUSED:
    case ECONNABORTED:
    case ENOTCONN:
    case EPIPE:
    case EBADF:
    case EIO:
    case ENXIO:
    case ENETDOWN:
    case ENETUNREACH:
    case EHOSTUNREACH: return hal::Status::disconnected;
    default: return hal::Status::comm_error;
  }
}

std::string describe_error(int errnum) {
  if (const unsigned code = exception_code(errnum); code != 0) {
    char head[40];
    std::snprintf(head, sizeof head, "modbus exception 0x%02X (", code);
    return std::string(head) + std::string(exception_name(code)) + ")";
  }
  switch (errnum) {
    case 0: return "no error";
    case ETIMEDOUT: return "timeout (no answer within the response timeout)";
    case EMBBADCRC: return "bad CRC in the reply";
    case EMBBADDATA: return "reply does not match the request (bad data)";
    case EMBBADEXC: return "invalid exception code in the reply";
    case EMBMDATA: return "too many registers requested";
    case EMBBADSLAVE: return "reply from the wrong unit id";
    default: return modbus_strerror(errnum);
  }
}

}  // namespace rotrax::modbus
