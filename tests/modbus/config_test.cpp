// The `backend: {type: modbus}` section of a job file: the documented example loads, and each
// kind of mistake is reported with file:line:column and the key.
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/job_file.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/modbus/backend.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

constexpr const char* kHead = R"(trajectory:
  rate_hz: 50
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 1.0, quat: [1, 0, 0, 0]}
backend:
  type: modbus
)";

class ModbusSection : public rotrax::test::JobFileTest {
 protected:
  ModbusSection() : JobFileTest("modbus_config", kHead) {}
};

TEST_F(ModbusSection, the_documented_examples_load) {
  for (const char* name : {"modbus_sim_gimbal.yaml", "modbus_rtu_gimbal.yaml"}) {
    const JobConfig job = load_job(std::filesystem::path(ROTRAX_SOURCE_DIR) / "config" / name);
    EXPECT_EQ(job.backend_type, "modbus") << name;
    EXPECT_EQ(job.stream, hal::CommandKind::joints) << name;
    const auto backend = job.make_backend();
    ASSERT_NE(backend, nullptr);
    EXPECT_EQ(backend->type(), "modbus");
  }
}

TEST_F(ModbusSection, a_minimal_section_uses_the_defaults) {
  const JobConfig job = load_job(write(""));
  EXPECT_EQ(job.make_backend()->type(), "modbus");
}

TEST_F(ModbusSection, an_unknown_transport_names_the_choices_and_the_position) {
  const std::string e = error_of("  transport: serial\n");
  EXPECT_THAT(e, HasSubstr(":8:")) << e;
  EXPECT_THAT(e, HasSubstr("backend.transport"));
  EXPECT_THAT(e, HasSubstr("tcp, rtu"));
}

TEST_F(ModbusSection, a_host_name_is_refused_for_an_ipv4_address) {
  EXPECT_THAT(error_of("  host: gimbal.local\n"), HasSubstr("backend.host"));
}

TEST_F(ModbusSection, rtu_keys_on_tcp_and_a_missing_device_are_refused) {
  EXPECT_THAT(error_of("  baud: 9600\n"), HasSubstr("transport: rtu"));
  EXPECT_THAT(error_of("  transport: rtu\n"), HasSubstr("device"));
  EXPECT_THAT(error_of("  transport: rtu\n  device: /dev/ttyUSB0\n  parity: mark\n"), HasSubstr("none, even, odd"));
  EXPECT_THAT(error_of("  transport: rtu\n  device: /dev/ttyUSB0\n  stop_bits: 3\n"), HasSubstr("1..2"));
}

TEST_F(ModbusSection, a_misspelled_key_is_caught) {
  const std::string e = error_of("  unit-id: 3\n");
  EXPECT_THAT(e, HasSubstr("unit-id"));
  EXPECT_THAT(e, HasSubstr("unit_id"));  // the hint
}

TEST_F(ModbusSection, register_layout_mistakes_are_caught_at_load) {
  const std::string e = error_of("  registers: {axis_command: 9}\n");
  EXPECT_THAT(e, HasSubstr("backend.registers"));
  EXPECT_THAT(e, HasSubstr("contiguous"));
  EXPECT_THAT(error_of("  registers: {base: 1}\n"), HasSubstr("below the address base"));
}

TEST_F(ModbusSection, axis_scaling_is_validated) {
  EXPECT_THAT(error_of("  axes:\n    - {scale: 0}\n"), HasSubstr("non-zero"));
  EXPECT_THAT(error_of("  axes:\n    - {sign: 2}\n"), HasSubstr("backend.axes[0].sign"));
  EXPECT_THAT(error_of("  axes:\n    - {scael: 2}\n"), HasSubstr("scale"));
}

TEST_F(ModbusSection, fc23_with_input_registers_is_contradictory) {
  EXPECT_THAT(error_of("  write_and_read: true\n  feedback_function: input\n"), HasSubstr("FC23"));
}

TEST_F(ModbusSection, durations_that_would_overflow_a_conversion_are_refused_with_the_bound) {
  // 1e9 s is 1e15 us: past the uint32 microseconds libmodbus takes.
  const std::string e = error_of("  response_timeout_s: 1e9\n");
  EXPECT_THAT(e, HasSubstr(":8:")) << e;
  EXPECT_THAT(e, HasSubstr("backend.response_timeout_s"));
  EXPECT_THAT(e, HasSubstr("60"));
  EXPECT_THAT(error_of("  frozen_time_s: 1e300\n"), HasSubstr("backend.frozen_time_s"));
  EXPECT_THAT(error_of("  reconnect_max_s: 1e12\n"),
              HasSubstr("backend.reconnect_max_s: expected a value in [0, 60] s"));
}

TEST_F(ModbusSection, a_scale_that_leaves_no_int32_range_is_refused) {
  const std::string e = error_of("  axes:\n    - {scale: 1e30}\n");
  EXPECT_THAT(e, HasSubstr("backend.axes[0].scale")) << e;
}

// One validate() for the loader and the constructor: the same config mistakes, the same key.
TEST(ModbusValidate, the_constructor_refuses_what_the_loader_refuses) {
  modbus::ModbusConfig c;
  c.response_timeout_s = 5000.0;  // 5e9 us: would wrap in uint32
  try {
    modbus::ModbusBackend b(c);
    FAIL() << "accepted";
  } catch (const modbus::ModbusConfigError& e) {
    EXPECT_EQ(e.key(), "response_timeout_s");
  }
  c = {};
  c.host = "gimbal.local";
  EXPECT_THROW(modbus::ModbusBackend{c}, modbus::ModbusConfigError);
  c = {};
  c.reconnect_initial_s = 1.0;
  c.reconnect_max_s = 0.5;
  EXPECT_THROW(modbus::validate(c), modbus::ModbusConfigError);
  c = {};
  c.enable_timeout_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(modbus::validate(c), modbus::ModbusConfigError);
  EXPECT_NO_THROW(modbus::validate(modbus::ModbusConfig{}));
}

}  // namespace
}  // namespace rotrax
