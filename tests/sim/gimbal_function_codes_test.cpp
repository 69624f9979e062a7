// Every function code against every register class of the simulated gimbal, over TCP and RTU,
// through raw requests from a plain libmodbus client: one write path answers FC06, FC16, FC22
// and FC23 alike (read-only and out-of-range registers get exception 2), the functions the
// device lacks get exception 1, bad quantities exception 3. Then FC22 on the controlword
// applies the command like any other write, and request decoding on its own.
#include <cerrno>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "../modbus/gimbal_fixture.hpp"
#include "request.hpp"

namespace rotrax::sim {
namespace {

using modbus::test::rtu_gimbal;
using modbus::test::tcp_gimbal;

// Register classes of the default map with three axes.
constexpr std::uint16_t kReadOnly = 100;    // statusword, in the feedback block 100..116
constexpr std::uint16_t kCommand = 0;       // controlword, in the command block 0..15
constexpr std::uint16_t kPlain = 50;        // writable, outside both blocks
constexpr std::uint16_t kOutOfRange = 300;  // beyond the 256 registers of the mapping

std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }
std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFF); }

// A PDU for `fc` aimed at register `at` (one register, or the write half of FC23; FC23 reads
// the statusword). Bodies of the functions the device lacks are well formed for their code.
std::vector<std::uint8_t> pdu(std::uint8_t fc, std::uint16_t at) {
  switch (fc) {
    case 0x01:
    case 0x02:
    case 0x03:
    case 0x04: return {fc, hi(at), lo(at), 0, 1};
    case 0x05: return {fc, hi(at), lo(at), 0xFF, 0x00};
    case 0x06: return {fc, hi(at), lo(at), 0, 0};
    case 0x0F: return {fc, hi(at), lo(at), 0, 1, 1, 0};
    case 0x10: return {fc, hi(at), lo(at), 0, 1, 2, 0, 0};
    case 0x16: return {fc, hi(at), lo(at), 0xFF, 0xFF, 0, 0};
    case 0x17: return {fc, 0, kReadOnly, 0, 1, hi(at), lo(at), 0, 1, 2, 0, 0};
    case 0x18: return {fc, hi(at), lo(at)};
    case 0x2B: return {fc, 0x0E, 1, 0};
    default: return {fc};  // 0x07, 0x0B, 0x0C, 0x11: no data
  }
}

// 0 = a normal response; otherwise the exception code.
struct Row {
  std::uint8_t fc;
  std::uint8_t read_only, command, plain, out_of_range;
};
constexpr std::uint8_t X1 = kIllegalFunction, X2 = kIllegalDataAddress;
const Row kTable[] = {
    // fc    100  0   50  300
    {0x01, X1, X1, X1, X1},  // read coils: none
    {0x02, X1, X1, X1, X1},  // read discrete inputs: none
    {0x03, 0, 0, 0, X2},     // read holding registers
    {0x04, 0, 0, 0, X2},     // read input registers
    {0x05, X1, X1, X1, X1},  // write single coil
    {0x06, X2, 0, 0, X2},    // write single register
    {0x07, X1, X1, X1, X1},  // read exception status (serial line)
    {0x0B, X1, X1, X1, X1},  // get comm event counter
    {0x0C, X1, X1, X1, X1},  // get comm event log
    {0x0F, X1, X1, X1, X1},  // write multiple coils
    {0x10, X2, 0, 0, X2},    // write multiple registers
    {0x11, X1, X1, X1, X1},  // report server id
    {0x16, X2, 0, 0, X2},    // mask write register
    {0x17, X2, 0, 0, X2},    // read/write multiple registers (the write half here)
    {0x18, X1, X1, X1, X1},  // read FIFO queue (framed by the MBAP length / the RTU silence)
    {0x2B, X1, X1, X1, X1},  // encapsulated interface (device identification)
};

class FunctionCodes : public ::testing::TestWithParam<bool> {  // true: rtu
 protected:
  void SetUp() override {
    g = std::make_unique<ModbusGimbal>(GetParam() ? rtu_gimbal() : tcp_gimbal());
    g->start();
    ctx =
        GetParam() ? modbus_new_rtu(g->pty_path().c_str(), 115200, 'N', 8, 1) : modbus_new_tcp("127.0.0.1", g->port());
    ASSERT_NE(ctx, nullptr);
    modbus_set_slave(ctx, 1);
    ASSERT_EQ(modbus_connect(ctx), 0);
    modbus_set_response_timeout(ctx, 2, 0);
  }
  void TearDown() override {
    modbus_close(ctx);
    modbus_free(ctx);
  }
  // Sends `body` (a PDU) to unit 1; returns 0 for a normal response, the exception code, or
  // -1 for no valid response.
  int exchange(const std::vector<std::uint8_t>& body) {
    std::vector<std::uint8_t> raw{1};
    raw.insert(raw.end(), body.begin(), body.end());
    if (modbus_send_raw_request(ctx, raw.data(), static_cast<int>(raw.size())) < 0) return -1;
    std::uint8_t rsp[MODBUS_MAX_ADU_LENGTH];
    const int n = modbus_receive_confirmation(ctx, rsp);
    const int h = modbus_get_header_length(ctx);
    if (n <= h) return -1;
    if (rsp[h] == body[0]) return 0;
    if (rsp[h] == (body[0] | 0x80) && n > h + 1) return rsp[h + 1];
    return -1;
  }
  std::uint16_t reg(int address) {
    std::uint16_t v = 0;
    EXPECT_EQ(modbus_read_registers(ctx, address, 1, &v), 1);
    return v;
  }
  std::unique_ptr<ModbusGimbal> g;
  modbus_t* ctx = nullptr;
};

TEST_P(FunctionCodes, every_function_code_against_every_register_class) {
  const std::pair<const char*, std::uint16_t> classes[] = {
      {"read-only", kReadOnly}, {"command", kCommand}, {"plain", kPlain}, {"out of range", kOutOfRange}};
  for (const Row& row : kTable) {
    const std::uint8_t expected[] = {row.read_only, row.command, row.plain, row.out_of_range};
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_EQ(exchange(pdu(row.fc, classes[c].second)), expected[c])
          << "FC" << static_cast<int>(row.fc) << " on a " << classes[c].first << " register (" << classes[c].second
          << ")";
    }
  }
  EXPECT_EQ(reg(kReadOnly), 0) << "no refused write reached the statusword";
}

TEST_P(FunctionCodes, bad_quantities_get_exception_3) {
  EXPECT_EQ(exchange({0x03, 0, 0, 0, 0}), kIllegalDataValue);                          // read 0 registers
  EXPECT_EQ(exchange({0x03, 0, 0, 0, 126}), kIllegalDataValue);                        // more than 125
  EXPECT_EQ(exchange({0x10, 0, 50, 0, 1, 4, 0, 0, 0, 0}), kIllegalDataValue);          // byte count 4 for 1 register
  EXPECT_EQ(exchange({0x17, 0, 100, 0, 0, 0, 50, 0, 1, 2, 0, 0}), kIllegalDataValue);  // FC23 reading 0
}

TEST_P(FunctionCodes, a_code_of_0x80_or_more_gets_exception_1_under_its_own_code) {
  // Codes 128..255 are reserved for exception replies (4.1): illegal function, and the reply's code
  // is the request's | 0x80, itself (libmodbus alone adds 0x80 in 8 bits and answers another code).
  for (const std::uint8_t fc : {std::uint8_t{0x80}, std::uint8_t{0x83}, std::uint8_t{0xF6}, std::uint8_t{0xFF}}) {
    const std::uint8_t raw[] = {1, fc, 0, 0, 0, 1};
    ASSERT_GE(modbus_send_raw_request(ctx, raw, sizeof raw), 0);
    std::uint8_t rsp[MODBUS_MAX_ADU_LENGTH];
    const int n = modbus_receive_confirmation(ctx, rsp);
    const int h = modbus_get_header_length(ctx);
    ASSERT_GT(n, h + 1) << "FC" << int{fc};
    EXPECT_EQ(rsp[h], fc) << "FC" << int{fc};
    EXPECT_EQ(rsp[h + 1], MODBUS_EXCEPTION_ILLEGAL_FUNCTION) << "FC" << int{fc};
  }
  EXPECT_EQ(reg(kReadOnly), 0);  // and the link still answers
}

TEST_P(FunctionCodes, a_refused_write_and_read_changes_nothing) {
  // The read half is out of range: the write half (controlword = enable) must not be applied.
  EXPECT_EQ(exchange({0x17, 0x01, 0x2C, 0, 1, 0, 0, 0, 1, 2, 0, 1}), kIllegalDataAddress);
  EXPECT_EQ(reg(kCommand), 0);
  EXPECT_EQ(g->snapshot().commands, 0u);
}

TEST_P(FunctionCodes, mask_write_on_the_controlword_applies_the_command) {
  // Mode and watchdog first (controlword stays disable), then FC22 sets bit 0: enable.
  std::uint16_t block[16] = {modbus::kControlDisable, modbus::kModePosition, 7, 2000};
  ASSERT_EQ(modbus_write_registers(ctx, 0, 16, block), 16);
  EXPECT_EQ(reg(100), 0);
  ASSERT_EQ(modbus_mask_write_register(ctx, 0, 0xFFFE, modbus::kControlEnable), 1);
  EXPECT_EQ(reg(0), modbus::kControlEnable);
  EXPECT_EQ(reg(100), modbus::kStatusEnabled | modbus::kStatusFollowing);
  // And clearing it again disables, the same way an FC06 would.
  ASSERT_EQ(modbus_mask_write_register(ctx, 0, 0x0000, 0x0000), 1);
  EXPECT_EQ(reg(100), 0);
  EXPECT_EQ(g->snapshot().commands, 3u);
}

TEST_P(FunctionCodes, mask_write_on_the_statusword_is_refused) {
  EXPECT_EQ(modbus_mask_write_register(ctx, kReadOnly, 0, 0xFFFF), -1);
  EXPECT_EQ(errno, EMBXILADD);
  EXPECT_EQ(reg(kReadOnly), 0);
}

TEST_P(FunctionCodes, mask_write_on_a_fault_register_injects_like_a_write) {
  ASSERT_EQ(modbus_mask_write_register(ctx, kFaultParamRegister, 0, MODBUS_EXCEPTION_GATEWAY_PATH), 1);
  ASSERT_EQ(modbus_mask_write_register(ctx, kFaultRegister, 0, static_cast<std::uint16_t>(GimbalFault::exception)), 1);
  EXPECT_EQ(g->snapshot().fault, GimbalFault::exception);
  std::uint16_t v = 0;
  EXPECT_EQ(modbus_read_registers(ctx, 100, 1, &v), -1);
  EXPECT_EQ(errno, EMBXGPATH);
  ASSERT_EQ(modbus_mask_write_register(ctx, kFaultRegister, 0, 0), 1);  // served despite the fault
  EXPECT_EQ(g->snapshot().fault, GimbalFault::none);
}

INSTANTIATE_TEST_SUITE_P(Transports, FunctionCodes, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return std::string(i.param ? "rtu" : "tcp"); });

// ---- decoding alone --------------------------------------------------------------------------

TEST(DecodeRequest, mask_write_computes_the_specified_result) {
  // Specification 6.16's example: current 0x12, and 0xF2, or 0x25 -> 0x17.
  const std::uint8_t p[] = {0x16, 0, 4, 0, 0xF2, 0, 0x25};
  const Request r = decode_request(p);
  ASSERT_EQ(r.exception, 0);
  EXPECT_EQ(r.write.start, 4u);
  EXPECT_EQ(r.write.count, 1u);
  EXPECT_EQ(r.value(0, 0x12), 0x17);
}

TEST(DecodeRequest, short_or_empty_pdus_are_refused_not_read_past) {
  EXPECT_EQ(decode_request({}).exception, kIllegalFunction);
  for (const std::uint8_t fc : std::initializer_list<std::uint8_t>{0x03, 0x04, 0x06, 0x10, 0x16, 0x17}) {
    const std::uint8_t p[] = {fc, 0, 0};
    EXPECT_EQ(decode_request(p).exception, kIllegalDataValue) << static_cast<int>(fc);
  }
  const std::uint8_t truncated[] = {0x10, 0, 0, 0, 2, 4, 0, 1};  // 2 registers, 1 value present
  EXPECT_EQ(decode_request(truncated).exception, kIllegalDataValue);
}

TEST(DecodeRequest, quantity_limits_of_the_specification) {
  const std::uint8_t read125[] = {0x03, 0, 0, 0, 125};
  EXPECT_EQ(decode_request(read125).exception, 0);
  std::vector<std::uint8_t> w123{0x10, 0, 0, 0, 123, 246};  // 2 * 123 = 246 bytes
  w123.resize(6 + 246);
  EXPECT_EQ(decode_request(w123).exception, 0);
  w123[4] = 124;
  w123[5] = 248;
  w123.resize(6 + 248);
  EXPECT_EQ(decode_request(w123).exception, kIllegalDataValue);
}

}  // namespace
}  // namespace rotrax::sim
