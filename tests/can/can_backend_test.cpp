// CanBackend against simulated CiA 402 drives on the in-process bus: bring-up, streaming with
// scaling, stop and disable, counters, candump log, bus-load refusal, the raw-frame profile.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include "can_fixture.hpp"
#include "rotrax/can/canopen.hpp"

namespace rotrax::can::test {
namespace {

Setpoint joints(std::initializer_list<double> q, std::initializer_list<double> v = {}) {
  Setpoint sp;
  sp.joint_count = static_cast<std::uint8_t>(q.size());
  std::size_t i = 0;
  for (double x : q) sp.joint_pos[i++] = x;
  i = 0;
  for (double x : v) sp.joint_vel[i++] = x;
  return sp;
}

TEST_F(CanBusTest, bring_up_enables_every_drive_and_holds_the_measured_position) {
  add_drive(3, 0.5);
  add_drive(4, -1.25);
  auto b = make_backend(config_for({joint("pan", 3), joint("tilt", 4)}), {"pan", "tilt"});
  b->activate();
  for (const auto& d : drives) {
    EXPECT_EQ(d->drive().state(), cia402::State::operation_enabled);
    EXPECT_EQ(d->drive().nmt_state(), canopen::NmtState::operational);
    // 0x607A was set to the measured 0x6064 before enabling: no jump.
    EXPECT_EQ(d->drive().target_counts(), d->drive().position_counts());
    EXPECT_EQ(d->drive().controlword_history(),
              (std::vector<std::uint16_t>{cia402::kShutdown, cia402::kSwitchOn, cia402::kEnableOperation}));
  }
  hal::Feedback fb;
  ASSERT_EQ(cycle(*b, joints({0.5, -1.25}), fb), hal::Status::ok) << b->fault_message();
  EXPECT_NEAR(fb.position[0], 0.5, 2 * std::numbers::pi / 4096);
  EXPECT_NEAR(fb.position[1], -1.25, 2 * std::numbers::pi / 4096);
  EXPECT_TRUE(fb.fresh);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
  for (const auto& d : drives) EXPECT_EQ(d->drive().nmt_state(), canopen::NmtState::pre_operational);
}

TEST_F(CanBusTest, a_drive_in_fault_is_reset_with_a_rising_edge_before_enabling) {
  sim::SimDriveOptions o;
  o.boot_in_fault = true;  // e.g. undervoltage at power-up: NMT reset node does not clear it
  auto& d = add_drive(3, 0.0, o);
  auto b = make_backend(config_for({joint("j", 3)}), {"j"});
  b->activate();
  EXPECT_EQ(d.drive().state(), cia402::State::operation_enabled);
  EXPECT_EQ(d.drive().controlword_history(), (std::vector<std::uint16_t>{cia402::kFaultReset, cia402::kShutdown,
                                                                         cia402::kSwitchOn, cia402::kEnableOperation}));
}

TEST_F(CanBusTest, targets_are_scaled_by_counts_gear_sign_and_offset) {
  auto& a = add_drive(3);
  auto& c = add_drive(5);
  CanJoint j1 = joint("a", 3, 10000.0);
  j1.scale.gear_ratio = 50.0;
  CanJoint j2 = joint("b", 5, 4096.0);
  j2.scale.sign = -1.0;
  j2.scale.offset = 0.25;
  auto b = make_backend(config_for({j1, j2}), {"b", "a"});  // axis order differs from the config
  b->activate();
  hal::Feedback fb;
  const double qa = 0.01, qb = 0.3;
  ASSERT_EQ(cycle(*b, joints({qb, qa}), fb), hal::Status::ok) << b->fault_message();
  // counts = sign * (q - offset) * gear * cpr / (2 pi), rounded.
  EXPECT_EQ(a.drive().target_counts(), std::lround(qa * 50.0 * 10000.0 / (2 * std::numbers::pi)));
  EXPECT_EQ(c.drive().target_counts(), std::lround(-(qb - 0.25) * 4096.0 / (2 * std::numbers::pi)));
}

TEST_F(CanBusTest, streaming_follows_the_setpoints_and_reports_fresh_feedback) {
  add_drive(3);
  auto b = make_backend(config_for({joint("j", 3)}), {"j"});
  b->activate();
  hal::Feedback fb;
  double q = 0.0;
  for (int k = 0; k < 400; ++k) {
    q = 0.2 * std::sin(2 * std::numbers::pi * 0.5 * k * kPeriod);
    const hal::Status s = cycle(*b, joints({q}), fb);
    ASSERT_TRUE(s == hal::Status::ok) << k << " " << hal::to_string(s) << " " << b->fault_message();
  }
  EXPECT_TRUE(fb.fresh);
  EXPECT_NEAR(fb.position[0], q, 0.02);  // the servo model lags the target a little
  EXPECT_EQ(drives[0]->drive().target_counts(), std::lround(q * 4096.0 / (2 * std::numbers::pi)));
  const auto counters = b->counters();
  const auto find = [&](const std::string& n) {
    for (const auto& [k, v] : counters) {
      if (k == n) return v;
    }
    return -1.0;
  };
  EXPECT_EQ(find("can_tx_dropped"), 0.0);
  EXPECT_EQ(find("can_cycles"), 400.0);
  EXPECT_EQ(find("can_fault"), 0.0);
}

TEST_F(CanBusTest, velocity_offset_and_velocity_feedback_use_the_second_pdos) {
  // A fine encoder (2^20 counts/rev), so that a 0.1 rad/s ramp moves the target every cycle.
  sim::SimDriveOptions fine;
  fine.counts_per_rev = 1 << 20;
  auto& d = add_drive(3, 0.0, fine);
  CanConfig c = config_for({joint("j", 3, 1 << 20)});
  c.velocity_offset = true;
  c.velocity_feedback = true;
  auto b = make_backend(c, {"j"});
  b->activate();
  hal::Feedback fb;
  for (int k = 0; k < 300; ++k) ASSERT_EQ(cycle(*b, joints({0.1 * k * kPeriod}, {0.1}), fb), hal::Status::ok);
  // 0.1 rad/s feed-forward -> counts/s, and the drive's own velocity comes back through TPDO2.
  EXPECT_NEAR(fb.velocity[0], 0.1, 0.01);
  EXPECT_NEAR(d.drive().target_counts(), 0.1 * 299 * kPeriod * (1 << 20) / (2 * std::numbers::pi), 0.5);
}

TEST_F(CanBusTest, stop_quick_stops_and_deactivate_disables_every_drive) {
  add_drive(3);
  add_drive(4);
  auto b = make_backend(config_for({joint("a", 3), joint("b", 4)}), {"a", "b"});
  b->activate();
  hal::Feedback fb;
  ASSERT_EQ(cycle(*b, joints({0.0, 0.0}), fb), hal::Status::ok);
  b->stop();
  bus.advance_to(bus.now_ns() + 1'000'000);
  for (const auto& d : drives) EXPECT_EQ(d->drive().state(), cia402::State::quick_stop_active);
  b->stop();  // idempotent
  b->deactivate();
  for (const auto& d : drives) EXPECT_EQ(d->drive().state(), cia402::State::switch_on_disabled);
  b->deactivate();
  EXPECT_EQ(b->read(now(), fb), hal::Status::not_active);
  EXPECT_EQ(b->write(now(), joints({0.0, 0.0})), hal::Status::not_active);
}

TEST_F(CanBusTest, reactivation_after_deactivate_brings_the_drives_up_again) {
  auto& d = add_drive(3);
  auto b = make_backend(config_for({joint("j", 3)}), {"j"});
  b->activate();
  b->deactivate();
  b->activate();
  EXPECT_EQ(d.drive().state(), cia402::State::operation_enabled);
  b->deactivate();
}

TEST_F(CanBusTest, every_frame_goes_to_the_candump_log) {
  add_drive(3);
  const auto path = std::filesystem::temp_directory_path() / "rotrax_can_backend_test.log";
  CanConfig c = config_for({joint("j", 3)});
  c.log_path = path.string();
  auto b = make_backend(c, {"j"});
  b->activate();
  hal::Feedback fb;
  for (int k = 0; k < 10; ++k) ASSERT_EQ(cycle(*b, joints({0.0}), fb), hal::Status::ok);
  b->deactivate();
  const auto& m = b->master()->counters();
  const std::uint64_t expected = m.tx_frames + m.rx_frames;
  b.reset();
  std::ifstream in(path);
  const std::regex re(R"(^\(\d+\.\d{6}\) vbus0 ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]{2})*$)");
  std::string line;
  std::uint64_t lines = 0, syncs = 0, nmt_reset = 0;
  while (std::getline(in, line)) {
    ++lines;
    EXPECT_TRUE(std::regex_match(line, re)) << line;
    if (line.ends_with(" 080#")) ++syncs;
    if (line.ends_with(" 000#8103")) ++nmt_reset;
  }
  EXPECT_EQ(lines, expected);
  EXPECT_GE(syncs, 10u);
  EXPECT_EQ(nmt_reset, 1u);
  std::filesystem::remove(path);
}

TEST_F(CanBusTest, a_config_above_the_bus_load_ceiling_is_refused_with_the_numbers) {
  std::vector<CanJoint> six;
  std::vector<std::string> names;
  for (std::uint8_t n = 1; n <= 6; ++n) {
    six.push_back(joint("j" + std::to_string(n), n));
    names.push_back("j" + std::to_string(n));
  }
  CanConfig c = config_for(six);
  try {
    (void)make_backend(c, names);
    FAIL() << "expected a refusal";
  } catch (const CanError& e) {
    const std::string what = e.what();
    // 6 x (RPDO1 + TPDO1) x 115 bit + SYNC 55 bit at 1 kHz + 60 heartbeats/s x 65 bit
    // = 1 380 000 + 55 000 + 3 900 bit/s of 1 Mbit/s = 143.9 %.
    EXPECT_NE(what.find("143.9 %"), std::string::npos) << what;
    EXPECT_NE(what.find("ceiling 70.0 %"), std::string::npos) << what;
    EXPECT_NE(what.find("1438900 bit/s of 1000000 bit/s"), std::string::npos) << what;
  }
  c.bitrate = 1e6;
  c.bus_load_ceiling = 1.0;
  c.joints.resize(3);
  names.resize(3);
  EXPECT_NO_THROW((void)make_backend(c, names));  // 3 drives: 74.7 % under a 100 % ceiling
}

TEST_F(CanBusTest, configure_refuses_axes_the_config_does_not_name) {
  try {
    (void)make_backend(config_for({joint("pan", 3)}), {"yaw"});
    FAIL();
  } catch (const CanError& e) {
    EXPECT_NE(std::string(e.what()).find("no joint named 'yaw'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CanBackend(config_for({joint("a", 3), joint("b", 3)}), factory()), CanError);  // node used twice
  EXPECT_THROW(CanBackend(config_for({joint("a", 0)}), factory()), CanError);                 // node id 0
}

TEST_F(CanBusTest, raw_profile_sends_one_frame_of_scaled_fields_per_cycle) {
  std::error_code ec;
  auto device = bus.open_port(ec);
  CanConfig c = config_for({joint("roll", 0), joint("pitch", 0)});
  c.profile = CanProfile::raw;
  c.raw_command.id = 0x321;
  c.raw_command.len = 4;
  c.raw_command.count = 2;
  c.raw_command.big_endian = true;
  c.raw_command.fields[0] = {0, 2, true, 100.0 * 180.0 / std::numbers::pi};
  c.raw_command.fields[1] = {2, 2, true, 100.0 * 180.0 / std::numbers::pi};
  auto b = std::make_unique<CanBackend>(c, factory());
  hal::BackendSetup setup;
  setup.stream = hal::CommandKind::euler;
  setup.axis_names = {"pitch", "roll"};
  b->configure(setup);
  b->activate();
  Setpoint sp;
  sp.euler = {std::numbers::pi / 180 * 12.34, -std::numbers::pi / 180 * 1.0, 0.0};  // pitch, roll (axis order)
  ASSERT_EQ(b->write(now(), sp), hal::Status::ok);
  Frame f;
  ASSERT_FALSE(device->receive(f));
  EXPECT_EQ(f.id, 0x321u);
  // Field 0 = roll = -1 deg = -100 = 0xFF9C, field 1 = pitch = 1234 = 0x04D2 (big-endian).
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[1], 0x9C);
  EXPECT_EQ(f.data[2], 0x04);
  EXPECT_EQ(f.data[3], 0xD2);
  b->deactivate();
}

TEST_F(CanBusTest, raw_profile_reads_feedback_frames) {
  std::error_code ec;
  auto device = bus.open_port(ec);
  CanConfig c = config_for({joint("yaw", 0)});
  c.profile = CanProfile::raw;
  c.raw_command.id = 0x100;
  c.raw_command.len = 4;
  c.raw_command.count = 1;
  c.raw_command.fields[0] = {0, 4, true, 1e4};
  RawLayout fbl = c.raw_command;
  fbl.id = 0x101;
  c.raw_feedback = fbl;
  c.boot_timeout_s = 0.01;
  auto b = std::make_unique<CanBackend>(c, factory());
  hal::BackendSetup setup;
  setup.axis_names = {"yaw"};
  b->configure(setup);
  EXPECT_THROW(b->activate(), CanError);  // no feedback frame yet
  const std::array<double, 1> v{0.5};
  ASSERT_FALSE(device->send(encode_raw(fbl, v)));
  b->activate();
  hal::Feedback out;
  ASSERT_FALSE(device->send(encode_raw(fbl, v)));
  EXPECT_EQ(b->read(now(), out), hal::Status::ok);
  EXPECT_DOUBLE_EQ(out.position[0], 0.5);
}

}  // namespace
}  // namespace rotrax::can::test
