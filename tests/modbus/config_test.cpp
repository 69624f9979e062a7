// The `backend: {type: modbus}` section of a job file: the documented example loads, and each
// kind of mistake is reported with file:line:column and the key.
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rotrax/config/job.hpp"
#include "../support/job_file.hpp"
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

class ModbusSection : public testing::JobFileTest {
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

}  // namespace
}  // namespace rotrax
