// libFuzzer target: the simulated gimbal's request decoder (sim/modbus_gimbal/request.hpp), the
// part of its request handler that reads bytes off the wire. The input is one request PDU
// (function code first). Properties, from the Modbus Application Protocol Specification V1.1b3
// (sections 6 and 7):
//   - the answer is an exception 1 (unknown function) or 3 (bad quantity or byte count), or a
//     request the handler can execute: never another code, never a read past the PDU;
//   - an executable read asks for 1..125 registers, a write for 1..123 (FC16) or 1..121 (FC23),
//     and its values lie inside the PDU;
//   - bytes after a complete PDU change nothing (the handler is given whole ADUs).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "request.hpp"

namespace sim = rotrax::sim;

namespace {

bool same(const sim::Request& a, const sim::Request& b, const std::uint8_t* pa, const std::uint8_t* pb) {
  const bool values_same = (a.values == nullptr && b.values == nullptr) ||
                           (a.values != nullptr && b.values != nullptr && a.values - pa == b.values - pb);
  return a.function == b.function && a.exception == b.exception && a.read.start == b.read.start &&
         a.read.count == b.read.count && a.input_registers == b.input_registers && a.write.start == b.write.start &&
         a.write.count == b.write.count && a.mask == b.mask && a.and_mask == b.and_mask && a.or_mask == b.or_mask &&
         values_same;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // An exact-size copy: AddressSanitizer reports any read past the PDU.
  const std::vector<std::uint8_t> pdu(data, data + size);
  const sim::Request r = sim::decode_request({pdu.data(), pdu.size()});
  if (size == 0) {
    if (r.exception != sim::kIllegalFunction) std::abort();
    return 0;
  }
  if (r.function != pdu[0]) std::abort();
  const std::uint8_t fc = pdu[0];
  const bool known = fc == 0x03 || fc == 0x04 || fc == 0x06 || fc == 0x10 || fc == 0x16 || fc == 0x17;
  if (!known) {
    if (r.exception != sim::kIllegalFunction) std::abort();
    return 0;
  }
  if (r.exception != 0) {
    if (r.exception != sim::kIllegalDataValue) std::abort();
  } else {
    if (r.read.count == 0 && r.write.count == 0) std::abort();  // nothing to do is not a request
    if (r.read.count > 125 || r.read.start > 0xFFFF) std::abort();
    if (r.input_registers != (fc == 0x04)) std::abort();
    const std::uint32_t max_write = fc == 0x17 ? 121 : fc == 0x10 ? 123 : 1;
    if (r.write.count > max_write || r.write.start > 0xFFFF) std::abort();
    if (r.mask != (fc == 0x16)) std::abort();
    if (r.write.count > 0 && !r.mask) {
      const std::uint8_t* lo = pdu.data();
      const std::uint8_t* hi = pdu.data() + pdu.size();
      if (r.values == nullptr || r.values < lo || r.values + 2 * r.write.count > hi) std::abort();
    }
    // Every value the handler will write can be read (ASan checks the bytes read).
    volatile std::uint32_t sink = 0;
    for (std::uint32_t i = 0; i < r.write.count; ++i) sink = sink + r.value(i, static_cast<std::uint16_t>(i * 7919U));
    // FC22 (specification 6.16): (current AND and_mask) OR (or_mask AND NOT and_mask).
    if (r.mask) {
      const std::uint16_t cur = 0xA5C3;
      const auto want = static_cast<std::uint16_t>((cur & r.and_mask) | (r.or_mask & ~r.and_mask));
      if (r.value(0, cur) != want) std::abort();
    }
  }
  // Trailing bytes after the PDU change nothing.
  std::vector<std::uint8_t> longer(pdu);
  longer.insert(longer.end(), {0xFF, 0x00, 0x7D});
  const sim::Request l = sim::decode_request({longer.data(), longer.size()});
  if (r.exception == 0 && !same(r, l, pdu.data(), longer.data())) std::abort();
  return 0;
}
