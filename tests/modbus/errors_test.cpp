// Naming and classification of libmodbus failures.
#include "rotrax/modbus/errors.hpp"

#include <cerrno>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

namespace rotrax::modbus {
namespace {

using ::testing::HasSubstr;

TEST(ModbusErrors, exceptions_are_named_with_their_code) {
  EXPECT_THAT(describe_error(EMBXILADD), HasSubstr("0x02"));
  EXPECT_THAT(describe_error(EMBXILADD), HasSubstr("illegal data address"));
  EXPECT_THAT(describe_error(EMBXILVAL), HasSubstr("illegal data value"));
  EXPECT_THAT(describe_error(EMBXSFAIL), HasSubstr("server device failure"));
  EXPECT_THAT(describe_error(EMBXGPATH), HasSubstr("gateway path unavailable"));
  EXPECT_THAT(describe_error(EMBXGTAR), HasSubstr("gateway target"));
  EXPECT_EQ(exception_code(EMBXGTAR), 0x0Bu);
  EXPECT_EQ(exception_code(ETIMEDOUT), 0u);
}

TEST(ModbusErrors, classification_separates_device_link_and_timeouts) {
  EXPECT_EQ(classify_error(EMBXILFUN), hal::Status::device_fault);
  EXPECT_EQ(classify_error(EMBXGTAR), hal::Status::device_fault);
  EXPECT_EQ(classify_error(ETIMEDOUT), hal::Status::timeout);
  EXPECT_EQ(classify_error(EMBBADCRC), hal::Status::comm_error);
  EXPECT_EQ(classify_error(EMBBADDATA), hal::Status::comm_error);
  EXPECT_EQ(classify_error(ECONNRESET), hal::Status::disconnected);
  EXPECT_EQ(classify_error(EPIPE), hal::Status::disconnected);
  EXPECT_EQ(classify_error(ECONNREFUSED), hal::Status::disconnected);
  EXPECT_THAT(describe_error(EMBBADCRC), HasSubstr("CRC"));
  EXPECT_THAT(describe_error(ETIMEDOUT), HasSubstr("timeout"));
}

}  // namespace
}  // namespace rotrax::modbus
