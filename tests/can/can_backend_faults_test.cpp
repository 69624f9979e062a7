// Bad input and faults on the in-process bus: each gives a clear message (or status) and leaves
// no drive enabled. Faults during a run latch; deactivate() disables whatever can still be reached.
#include <cmath>
#include <numbers>

#include "can_fixture.hpp"
#include "rotrax/can/canopen.hpp"

namespace rotrax::can::test {
namespace {

Setpoint hold(std::size_t n) {
  Setpoint sp;
  sp.joint_count = static_cast<std::uint8_t>(n);
  return sp;
}

std::string activate_error(CanBackend& b) {
  try {
    b.activate();
  } catch (const CanError& e) {
    return e.what();
  }
  return "(activate() did not throw)";
}

double counter(const CanBackend& b, const std::string& name) {
  for (const auto& [k, v] : b.counters()) {
    if (k == name) return v;
  }
  return -1.0;
}

class CanFaultTest : public CanBusTest {
 protected:
  // Two drives enabled and streaming; returns the backend.
  std::unique_ptr<CanBackend> running(CanConfig c = config_for({joint("a", 3), joint("b", 4)})) {
    add_drive(3);
    add_drive(4);
    auto b = make_backend(c, {"a", "b"});
    b->activate();
    hal::Feedback fb;
    for (int k = 0; k < 5; ++k) EXPECT_EQ(cycle(*b, hold(2), fb), hal::Status::ok) << b->fault_message();
    return b;
  }
  // Cycles until read() reports something other than ok (at most n cycles).
  hal::Status run_until_fault(CanBackend& b, int n = 1000) {
    hal::Feedback fb;
    for (int k = 0; k < n; ++k) {
      const hal::Status s = cycle(b, hold(2), fb);
      if (s != hal::Status::ok && s != hal::Status::no_data) return s;
    }
    return hal::Status::ok;
  }
};

TEST_F(CanFaultTest, a_missing_interface_names_it_and_says_how_to_create_it) {
  CanBackend b(config_for({joint("a", 3)}));  // the real SocketCAN opener
  hal::BackendSetup setup;
  setup.axis_names = {"a"};
  try {
    b.configure(setup);
    FAIL() << "configure() opened a missing interface";
  } catch (const CanError& e) {
    const std::string what = e.what();
    // On a kernel without CAN the message says so instead.
    EXPECT_TRUE(what.find("'vbus0' does not exist") != std::string::npos ||
                what.find("no SocketCAN") != std::string::npos)
        << what;
  }
}

TEST_F(CanFaultTest, a_down_interface_is_refused_at_configure) {
  bus.set_down(true);
  try {
    (void)make_backend(config_for({joint("a", 3)}), {"a"});
    FAIL();
  } catch (const CanError& e) {
    EXPECT_NE(std::string(e.what()).find("vbus0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("down"), std::string::npos) << e.what();
  }
}

TEST_F(CanFaultTest, a_wrong_node_id_says_which_nodes_were_heard) {
  add_drive(3);
  auto b = make_backend(config_for({joint("a", 4)}), {"a"});
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("node 4 sent no boot-up"), std::string::npos) << what;
  EXPECT_NE(what.find("nodes heard on the bus: 3"), std::string::npos) << what;
  EXPECT_NE(what.find("wrong node id"), std::string::npos) << what;
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, no_boot_up_fails_activation_and_enables_nothing) {
  sim::SimDriveOptions o;
  o.no_boot_up = true;
  add_drive(3);
  add_drive(4, 0.0, o);
  auto b = make_backend(config_for({joint("a", 3), joint("b", 4)}), {"a", "b"});
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("node 4 sent no boot-up within 2 s"), std::string::npos) << what;
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, an_sdo_abort_names_the_object_and_the_abort_code) {
  sim::SimDriveOptions o;
  o.abort_index = 0x60C2;
  add_drive(3, 0.0, o);
  auto b = make_backend(config_for({joint("a", 3)}), {"a"});
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("node 3: SDO write 0x60C2:01"), std::string::npos) << what;
  EXPECT_NE(what.find("0x08000022"), std::string::npos) << what;
  EXPECT_NE(what.find("present device state"), std::string::npos) << what;
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, an_sdo_timeout_is_reported_after_the_configured_time) {
  sim::SimDriveOptions o;
  o.sdo_silent = true;
  add_drive(3, 0.0, o);
  CanConfig c = config_for({joint("a", 3)});
  c.sdo_timeout_s = 0.05;
  auto b = make_backend(c, {"a"});
  const std::int64_t t0 = bus.now_ns();
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("no response within 0.05 s"), std::string::npos) << what;
  EXPECT_GE(bus.now_ns() - t0, 50'000'000);  // on the manual clock: the wait really lasted the timeout
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, a_drive_refusing_csp_is_reported_as_such) {
  sim::SimDriveOptions o;
  o.refuse_mode = true;
  add_drive(3, 0.0, o);
  auto b = make_backend(config_for({joint("a", 3)}), {"a"});
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("0x6060:00 = 0x08"), std::string::npos) << what;
  EXPECT_NE(what.find("refused cyclic synchronous position mode"), std::string::npos) << what;
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, a_drive_that_cannot_be_enabled_times_out_with_its_state) {
  sim::SimDriveOptions o;
  o.boot_in_fault = true;
  o.stuck_fault = true;  // fault reset does not clear it
  add_drive(3, 0.0, o);
  auto b = make_backend(config_for({joint("a", 3)}), {"a"});
  const std::string what = activate_error(*b);
  EXPECT_NE(what.find("not operation enabled within 1 s"), std::string::npos) << what;
  EXPECT_NE(what.find("node 3 (joint 'a'): fault (statusword 0x0208)"), std::string::npos) << what;
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, heartbeat_loss_becomes_disconnected_with_the_node) {
  auto b = running();
  drives[1]->inject(sim::DriveFault::heartbeat_loss);
  EXPECT_EQ(run_until_fault(*b), hal::Status::disconnected);
  EXPECT_EQ(b->fault(), CanFault::heartbeat_lost);
  EXPECT_NE(b->fault_message().find("node 4 (joint 'b'): heartbeat lost"), std::string::npos) << b->fault_message();
  b->deactivate();
  EXPECT_NE(drives[0]->drive().state(), cia402::State::operation_enabled);  // the live one is disabled
}

TEST_F(CanFaultTest, emcy_becomes_a_device_fault_with_its_code) {
  auto b = running();
  drives[0]->inject(sim::DriveFault::emcy);
  EXPECT_EQ(run_until_fault(*b, 3), hal::Status::device_fault);
  EXPECT_EQ(b->fault(), CanFault::emcy);
  EXPECT_NE(b->fault_message().find("node 3 (joint 'a'): EMCY 0x2310 (current)"), std::string::npos)
      << b->fault_message();
  hal::Feedback fb;
  (void)b->read(now(), fb);
  EXPECT_EQ(fb.fault_code, (3u << 24) | (static_cast<std::uint32_t>(CanFault::emcy) << 16) | 0x2310u);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, a_statusword_fault_without_emcy_is_reported) {
  auto b = running();
  drives[1]->inject(sim::DriveFault::fault);
  EXPECT_EQ(run_until_fault(*b, 3), hal::Status::device_fault);
  EXPECT_NE(b->fault_message().find("node 4 (joint 'b'): left operation enabled: fault"), std::string::npos)
      << b->fault_message();
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, following_error_is_reported_as_such) {
  auto b = running();
  drives[0]->inject(sim::DriveFault::following_error);
  EXPECT_EQ(run_until_fault(*b, 3), hal::Status::device_fault);
  EXPECT_EQ(b->fault(), CanFault::following_error);
  EXPECT_NE(b->fault_message().find("following error"), std::string::npos) << b->fault_message();
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, a_reboot_mid_run_is_an_unexpected_boot_up) {
  auto b = running();
  drives[0]->inject(sim::DriveFault::reboot);
  EXPECT_EQ(run_until_fault(*b, 3), hal::Status::device_fault);
  EXPECT_EQ(b->fault(), CanFault::unexpected_boot_up);
  EXPECT_NE(b->fault_message().find("node 3 (joint 'a'): rebooted while running"), std::string::npos);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, bus_off_disconnects_and_the_drives_fall_out_on_their_sync_watchdog) {
  auto b = running();
  bus.set_bus_off(true);
  EXPECT_EQ(run_until_fault(*b, 3), hal::Status::disconnected);
  EXPECT_EQ(b->fault(), CanFault::bus_off);
  EXPECT_NE(b->fault_message().find("bus-off"), std::string::npos);
  b->deactivate();
  bus.advance_to(bus.now_ns() + 200'000'000);  // no SYNC reaches them: their watchdogs trip
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, an_enobufs_storm_drops_and_counts_but_never_sends_stale_targets) {
  auto b = running();
  hal::Feedback fb;
  bus.fail_sends(1000);
  Setpoint stale = hold(2);
  stale.joint_pos = {0.5, 0.5};
  // Dropped and counted; tolerated for max_dropped_cycles - 1 cycles, then a comm_error.
  EXPECT_EQ(cycle(*b, stale, fb), hal::Status::ok);
  EXPECT_GT(counter(*b, "can_tx_dropped"), 0.0);
  EXPECT_EQ(counter(*b, "can_dropped_cycles"), 1.0);
  EXPECT_EQ(cycle(*b, stale, fb), hal::Status::ok);
  EXPECT_EQ(cycle(*b, stale, fb), hal::Status::comm_error);
  EXPECT_NE(b->last_error().find("frames dropped in 3 cycles in a row"), std::string::npos) << b->last_error();
  EXPECT_EQ(counter(*b, "can_dropped_cycles"), 3.0);
  bus.fail_sends(0);
  Setpoint fresh = hold(2);
  fresh.joint_pos = {0.01, 0.02};
  EXPECT_EQ(cycle(*b, fresh, fb), hal::Status::ok);
  // The drive got the fresh target; the dropped one was never re-sent.
  EXPECT_EQ(drives[0]->drive().target_counts(), std::lround(0.01 * 4096 / (2 * std::numbers::pi)));
  EXPECT_EQ(drives[1]->drive().target_counts(), std::lround(0.02 * 4096 / (2 * std::numbers::pi)));
  // A short storm is absorbed by the retries within the cycle budget.
  bus.fail_sends(2);
  EXPECT_EQ(cycle(*b, fresh, fb), hal::Status::ok);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, malformed_and_unexpected_frames_are_ignored_and_counted) {
  auto b = running();
  std::error_code ec;
  auto noise = bus.open_port(ec);
  const auto send = [&](std::uint32_t id, std::uint8_t len, bool ext = false, bool rtr = false) {
    Frame f;
    f.id = id;
    f.len = len;
    f.extended = ext;
    f.rtr = rtr;
    f.data = {1, 2, 3, 4, 5, 6, 7, 8};
    ASSERT_FALSE(noise->send(f));
  };
  send(0x183, 3);               // TPDO1 of node 3, too short
  send(0x703, 1);               // heartbeat byte 0x01: not a state
  send(0x083, 2);               // EMCY too short
  send(0x583, 8);               // SDO response with command byte 0x01: not a valid specifier
  send(0x123, 8);               // an id nobody here uses
  send(0x1234567, 8, true);     // extended frame
  send(0x203, 0, false, true);  // remote request
  send(0x190, 6);               // TPDO1 of node 16 (not configured)
  hal::Feedback fb;
  EXPECT_EQ(cycle(*b, hold(2), fb), hal::Status::ok) << b->fault_message();
  EXPECT_EQ(counter(*b, "can_malformed_frames"), 4.0);
  EXPECT_EQ(counter(*b, "can_ignored_frames"), 4.0);
  // A well-formed but unsolicited SDO response is counted separately.
  ASSERT_FALSE(noise->send(canopen::sdo_download_ack(3, {0x6060, 0})));
  EXPECT_EQ(cycle(*b, hold(2), fb), hal::Status::ok);
  EXPECT_EQ(counter(*b, "can_unexpected_sdo"), 1.0);
  EXPECT_EQ(b->fault(), CanFault::none);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

TEST_F(CanFaultTest, a_receive_overflow_is_counted) {
  add_drive(3);
  auto b = std::make_unique<CanBackend>(
      config_for({joint("a", 3)}), [this](const std::string&, std::span<const RxFilter>) -> std::unique_ptr<Transport> {
        std::error_code ec;
        return bus.open_port(ec, 64);
      });
  hal::BackendSetup setup;
  setup.axis_names = {"a"};
  b->configure(setup);
  b->activate();
  std::error_code ec;
  auto flood = bus.open_port(ec);
  for (int i = 0; i < 100; ++i) ASSERT_FALSE(flood->send(canopen::heartbeat(3, canopen::NmtState::operational)));
  hal::Feedback fb;
  (void)cycle(*b, hold(1), fb);
  EXPECT_GE(counter(*b, "can_rx_overflows"), 36.0);
  b->deactivate();
}

// ---- Issue 16 item 5: unit conversions on the way to the drive never saturate silently ----

CanJoint fine_joint(std::string name, std::uint8_t node) {
  CanJoint j = joint(std::move(name), node, 1 << 20);
  j.scale.gear_ratio = 1000.0;  // 1.67e8 counts/rad: +-pi fits int32, 20 rad does not
  return j;
}

std::string validate_error(const CanConfig& c) {
  try {
    validate(c);
  } catch (const CanError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(CanFaultTest, a_target_that_would_saturate_int32_is_a_named_fault_and_is_not_sent) {
  sim::SimDriveOptions o;
  o.counts_per_rev = (1 << 20) * 1000.0;
  add_drive(3, 0.0, o);
  auto b = make_backend(config_for({fine_joint("j", 3)}), {"j"});
  b->activate();
  hal::Feedback fb;
  Setpoint sp = hold(1);
  sp.joint_pos[0] = 0.001;
  ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok) << b->fault_message();
  const std::int32_t sent = drives[0]->drive().target_counts();
  EXPECT_NE(sent, 0);
  sp.joint_pos[0] = 20.0;  // 3.3e9 counts
  EXPECT_EQ(b->write(now(), sp), hal::Status::device_fault);
  bus.advance_to(bus.now_ns() + 1'000'000);
  EXPECT_EQ(b->fault(), CanFault::target_range);
  EXPECT_NE(b->fault_message().find("node 3 (joint 'j'): command 20 is outside the int32 counts"), std::string::npos)
      << b->fault_message();
  EXPECT_NE(b->fault_message().find("never clamped"), std::string::npos);
  // The drive kept the last target in range (not INT32_MAX).
  EXPECT_EQ(drives[0]->drive().target_counts(), sent);
  b->deactivate();
  EXPECT_EQ(drives[0]->drive().state(), cia402::State::switch_on_disabled);
}

TEST(CanValidation, limits_that_do_not_fit_int32_counts_are_refused_with_the_limit_named) {
  CanConfig c = config_for({fine_joint("pan", 3)});
  c.joints[0].min_angle = -100.0;
  c.joints[0].max_angle = 100.0;
  const std::string e = validate_error(c);
  EXPECT_NE(e.find("joint 'pan': limits [-100, 100] rad would be"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the int32 range of 0x607A"), std::string::npos) << e;
  c.joints[0].min_angle = -10.0;
  c.joints[0].max_angle = 10.0;
  EXPECT_EQ(validate_error(c), "(no error)");
}

TEST(CanValidation, a_joint_without_limits_must_reach_a_turn_in_int32_counts) {
  CanJoint j = joint("pan", 3, 1e9);
  j.scale.gear_ratio = 10.0;  // 1.6e9 counts/rad: pi rad is 5e9 counts
  const std::string e = validate_error(config_for({j}));
  EXPECT_NE(e.find("joint 'pan': +-pi rad around the offset (no limits given) would be"), std::string::npos) << e;
  EXPECT_EQ(validate_error(config_for({fine_joint("pan", 3)})), "(no error)");
}

TEST(CanValidation, timeouts_that_would_overflow_nanoseconds_are_refused_by_key) {
  for (const char* key : {"sdo_timeout_s", "boot_timeout_s", "enable_timeout_s", "heartbeat_timeout_s"}) {
    CanConfig c = config_for({joint("j", 3)});
    const std::string k = key;
    double& t = k == "sdo_timeout_s"      ? c.sdo_timeout_s
                : k == "boot_timeout_s"   ? c.boot_timeout_s
                : k == "enable_timeout_s" ? c.enable_timeout_s
                                          : c.heartbeat_timeout_s;
    t = 1e300;
    const std::string e = validate_error(c);
    EXPECT_NE(e.find(k + " must be in (0, 3600] s, got 1e+300"), std::string::npos) << e;
    t = kMaxTimeoutS;
    EXPECT_EQ(validate_error(c), "(no error)") << key;
  }
}

}  // namespace
}  // namespace rotrax::can::test
