// The simulated CiA 402 drive on its own (no backend): boot-up, heartbeat, SDO server answers and
// aborts, PDO mapping, CSP targets applied at SYNC, the communication watchdog.
#include "sim_drive.hpp"

#include <gtest/gtest.h>

namespace rotrax::sim {
namespace {

using namespace can::canopen;
using can::Frame;

class SimDriveTest : public ::testing::Test {
 protected:
  static constexpr std::uint8_t kNode = 5;
  std::int64_t now = 0;
  SimDrive drive{[] {
                   SimDriveOptions o;
                   o.node = kNode;
                   return o;
                 }(),
                 0};
  std::vector<Frame> out;

  void boot() {
    now = drive.next_event_ns();
    drive.on_time(now, out);
  }
  std::optional<SdoMessage> sdo(const Frame& request) {
    out.clear();
    drive.on_frame(request, now, out);
    if (out.size() != 1) return std::nullopt;
    return decode_sdo(out[0]);
  }
  std::uint32_t abort_of(const Frame& request) {
    const auto m = sdo(request);
    return m && m->kind == SdoKind::abort ? m->value : 0;
  }
};

TEST_F(SimDriveTest, sends_its_boot_up_message_after_power_on_and_then_heartbeats) {
  EXPECT_GT(drive.next_event_ns(), 0);
  boot();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x705u);
  EXPECT_EQ(out[0].data[0], 0x00);
  out.clear();
  now = drive.next_event_ns();
  EXPECT_EQ(now, 2'000'000 + 100'000'000);  // boot delay + the power-on heartbeat time 100 ms
  drive.on_time(now, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].data[0], 0x7F);  // pre-operational
}

TEST_F(SimDriveTest, sdo_server_answers_reads_and_writes) {
  boot();
  const auto dt = sdo(sdo_upload(kNode, {0x1000, 0}));
  ASSERT_TRUE(dt);
  EXPECT_EQ(dt->kind, SdoKind::upload_reply);
  EXPECT_EQ(dt->value, 0x00020192u);  // CiA 402 servo drive
  const auto ack = sdo(sdo_download(kNode, {0x1017, 0}, 10, 2));
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->kind, SdoKind::download_ack);
  const auto hb = sdo(sdo_upload(kNode, {0x1017, 0}));
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->value, 10u);
  EXPECT_EQ(hb->size, 2);
}

TEST_F(SimDriveTest, sdo_server_aborts_with_the_matching_code) {
  boot();
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x6041, 0}, 1, 2)), abort_code::read_only);
  EXPECT_EQ(abort_of(sdo_upload(kNode, {0x2000, 0})), abort_code::no_object);
  EXPECT_EQ(abort_of(sdo_upload(kNode, {0x60C2, 7})), abort_code::no_sub_index);
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x1017, 0}, 10, 4)), abort_code::length_mismatch);
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x6060, 0}, 1, 1)), abort_code::value_range);  // only CSP
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x1600, 1}, mapping_entry(0x6077, 0, 16), 4)), abort_code::cannot_map);
  Frame segmented = sdo_download(kNode, {0x1008, 0}, 0, 4);
  segmented.data[0] = 0x21;
  EXPECT_EQ(abort_of(segmented), abort_code::bad_command);
}

TEST_F(SimDriveTest, other_nodes_requests_and_a_stopped_node_get_no_answer) {
  boot();
  EXPECT_FALSE(sdo(sdo_upload(kNode + 1, {0x1000, 0})));
  out.clear();
  drive.on_frame(nmt(NmtCommand::stop, kNode), now, out);
  EXPECT_FALSE(sdo(sdo_upload(kNode, {0x1000, 0})));
}

TEST_F(SimDriveTest, targets_take_effect_at_sync_in_operation_enabled) {
  boot();
  // Map RPDO1 / TPDO1 as rotrax does (synchronous, transmission type 1) and start.
  for (const Frame& f :
       {sdo_download(kNode, {0x1600, 0}, 0, 1), sdo_download(kNode, {0x1600, 1}, mapping_entry(0x6040, 0, 16), 4),
        sdo_download(kNode, {0x1600, 2}, mapping_entry(0x607A, 0, 32), 4), sdo_download(kNode, {0x1600, 0}, 2, 1),
        sdo_download(kNode, {0x1400, 2}, 1, 1), sdo_download(kNode, {0x1400, 1}, rpdo_id(1, kNode), 4),
        sdo_download(kNode, {0x1A00, 0}, 0, 1), sdo_download(kNode, {0x1A00, 1}, mapping_entry(0x6041, 0, 16), 4),
        sdo_download(kNode, {0x1A00, 2}, mapping_entry(0x6064, 0, 32), 4), sdo_download(kNode, {0x1A00, 0}, 2, 1),
        sdo_download(kNode, {0x1800, 2}, 1, 1), sdo_download(kNode, {0x1800, 1}, tpdo_id(1, kNode), 4),
        sdo_download(kNode, {0x6060, 0}, 8, 1)}) {
    const auto m = sdo(f);
    ASSERT_TRUE(m && m->kind == SdoKind::download_ack);
  }
  out.clear();
  drive.on_frame(nmt(NmtCommand::start, kNode), now, out);
  const auto step = [&](std::uint16_t cw, std::int32_t target) {
    out.clear();
    drive.on_frame(rpdo1(kNode, {cw, target}), now, out);
    EXPECT_TRUE(out.empty());  // nothing happens before the SYNC
    now += 1'000'000;
    drive.on_frame(sync(), now, out);
    EXPECT_EQ(out.size(), 1u);
    return decode_tpdo1(out.at(0), kNode);
  };
  EXPECT_EQ(can::cia402::decode(step(0x0006, 0)->statusword), can::cia402::State::ready_to_switch_on);
  EXPECT_EQ(can::cia402::decode(step(0x0007, 0)->statusword), can::cia402::State::switched_on);
  EXPECT_EQ(can::cia402::decode(step(0x000F, 0)->statusword), can::cia402::State::operation_enabled);
  std::int32_t pos = 0;
  for (int k = 0; k < 500; ++k) pos = step(0x000F, 1000)->position;
  EXPECT_NEAR(pos, 1000, 2);  // the servo settles on the target (25 Hz bandwidth, 0.5 s)
  // No SYNC for longer than the watchdog: the drive faults with EMCY 0x8130.
  out.clear();
  now += 150'000'000;
  drive.on_time(now, out);
  EXPECT_EQ(drive.state(), can::cia402::State::fault);
  std::optional<Emcy> e;
  for (const Frame& f : out) {
    if (!e) e = decode_emcy(f);
  }
  ASSERT_TRUE(e);
  EXPECT_EQ(e->node, kNode);
  EXPECT_EQ(e->code, 0x8130);
}

// ---- Conformance (issue 10 items 2-8): each test failed on the drive before the fix. ----

class SimDriveConformance : public SimDriveTest {
 protected:
  // Every frame the drive answers to `f`.
  std::vector<Frame> send(const Frame& f) {
    out.clear();
    drive.on_frame(f, now, out);
    return out;
  }
  std::uint32_t read(std::uint16_t index, std::uint8_t sub = 0) {
    const auto m = sdo(sdo_upload(kNode, {index, sub}));
    EXPECT_TRUE(m && m->kind == SdoKind::upload_reply) << std::hex << index << ":" << int(sub);
    return m ? m->value : 0xDEADBEEF;
  }
  void write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    const auto reply = send(sdo_download(kNode, {index, sub}, value, size));
    ASSERT_FALSE(reply.empty());
    const auto m = decode_sdo(reply[0]);
    ASSERT_TRUE(m && m->kind == SdoKind::download_ack) << std::hex << index << ":" << int(sub);
  }
  // TPDO1 = statusword + position with the given transmission type; RPDO1 as rotrax maps it.
  void map_and_start(std::uint8_t tpdo_type, std::uint16_t event_timer_ms = 0) {
    write(0x1600, 0, 0, 1);
    write(0x1600, 1, mapping_entry(0x6040, 0, 16), 4);
    write(0x1600, 2, mapping_entry(0x607A, 0, 32), 4);
    write(0x1600, 0, 2, 1);
    write(0x1400, 2, 1, 1);
    write(0x1400, 1, rpdo_id(1, kNode), 4);
    write(0x1A00, 0, 0, 1);
    write(0x1A00, 1, mapping_entry(0x6041, 0, 16), 4);
    write(0x1A00, 2, mapping_entry(0x6064, 0, 32), 4);
    write(0x1A00, 0, 2, 1);
    write(0x1800, 2, tpdo_type, 1);
    write(0x1800, 5, event_timer_ms, 2);
    write(0x1800, 1, tpdo_id(1, kNode), 4);
    send(nmt(NmtCommand::start, kNode));
  }
  static int count_id(const std::vector<Frame>& frames, std::uint32_t id) {
    int n = 0;
    for (const Frame& f : frames) n += f.id == id ? 1 : 0;
    return n;
  }
};

TEST_F(SimDriveConformance, the_cia301_mandatory_objects_0x1001_and_0x1018_are_there) {
  boot();
  EXPECT_EQ(read(0x1001), 0u);  // no error
  EXPECT_EQ(sdo(sdo_upload(kNode, {0x1001, 0}))->size, 1);
  EXPECT_EQ(read(0x1018, 0), 4u);  // highest sub-index: vendor, product, revision, serial
  EXPECT_EQ(read(0x1018, 2), 0x402u);
  EXPECT_EQ(read(0x1018, 4), kNode);
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x1018, 1}, 7, 4)), abort_code::read_only);
  EXPECT_EQ(abort_of(sdo_download(kNode, {0x1001, 0}, 0, 1)), abort_code::read_only);
  // An over-current EMCY: 0x1001 has generic + current, and the EMCY carries the same register.
  out.clear();
  drive.inject(DriveFault::emcy, now, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(decode_emcy(out[0])->error_register, 0x03);
  EXPECT_EQ(read(0x1001), 0x03u);
}

TEST_F(SimDriveConformance, the_statusword_is_valid_before_the_first_sync) {
  boot();
  EXPECT_EQ(can::cia402::decode(static_cast<std::uint16_t>(read(0x6041))), can::cia402::State::switch_on_disabled);
  EXPECT_EQ(read(0x6041) & 0x4F, 0x40u);
}

TEST_F(SimDriveConformance, a_controlword_written_by_sdo_takes_effect_on_receipt) {
  boot();
  write(0x6040, 0, can::cia402::kShutdown, 2);
  EXPECT_EQ(drive.state(), can::cia402::State::ready_to_switch_on);
  EXPECT_EQ(can::cia402::decode(static_cast<std::uint16_t>(read(0x6041))), can::cia402::State::ready_to_switch_on);
  // 0x000F from ready to switch on: transitions 3 + 4 in one command (item 6).
  write(0x6040, 0, can::cia402::kEnableOperation, 2);
  EXPECT_EQ(drive.state(), can::cia402::State::operation_enabled);
  EXPECT_EQ(drive.syncs(), 0u);
}

TEST_F(SimDriveConformance, a_synchronous_rpdo_controlword_waits_for_the_sync) {
  boot();
  map_and_start(1);
  send(rpdo1(kNode, {can::cia402::kShutdown, 0}));
  EXPECT_EQ(drive.state(), can::cia402::State::switch_on_disabled);
  now += 1'000'000;
  send(sync());
  EXPECT_EQ(drive.state(), can::cia402::State::ready_to_switch_on);
}

TEST_F(SimDriveConformance, tpdo_transmission_type_2_goes_out_every_second_sync) {
  boot();
  map_and_start(2);
  int tpdos = 0;
  for (int k = 0; k < 6; ++k) {
    now += 1'000'000;
    tpdos += count_id(send(sync()), tpdo_id(1, kNode));
  }
  EXPECT_EQ(tpdos, 3);
}

TEST_F(SimDriveConformance, tpdo_transmission_type_240_goes_out_every_240th_sync) {
  boot();
  map_and_start(240);
  int tpdos = 0;
  for (int k = 0; k < 480; ++k) {
    now += 1'000'000;
    tpdos += count_id(send(sync()), tpdo_id(1, kNode));
  }
  EXPECT_EQ(tpdos, 2);
}

TEST_F(SimDriveConformance, tpdo_type_255_goes_out_on_a_change_and_on_the_event_timer) {
  boot();
  map_and_start(255, 10);
  // Right at the start (first event), then nothing on SYNC, then one per 10 ms timer.
  out.clear();
  now += 1'000'000;
  drive.on_time(now, out);
  int tpdos = count_id(out, tpdo_id(1, kNode));
  for (int k = 0; k < 5; ++k) {
    now += 1'000'000;
    tpdos += count_id(send(sync()), tpdo_id(1, kNode));
  }
  EXPECT_EQ(tpdos, 1);
  EXPECT_LE(drive.next_event_ns(), now + 10'000'000);
  for (int k = 0; k < 3; ++k) {
    out.clear();
    now = drive.next_event_ns();
    drive.on_time(now, out);
    tpdos += count_id(out, tpdo_id(1, kNode));
  }
  EXPECT_EQ(tpdos, 4);
  // A change (the statusword, by an SDO controlword) goes out at once.
  const auto reply = send(sdo_download(kNode, {0x6040, 0}, can::cia402::kShutdown, 2));
  ASSERT_EQ(count_id(reply, tpdo_id(1, kNode)), 1);
  const auto status = decode_tpdo1(reply[1].id == tpdo_id(1, kNode) ? reply[1] : reply[0], kNode);
  EXPECT_EQ(can::cia402::decode(status->statusword), can::cia402::State::ready_to_switch_on);
}

TEST_F(SimDriveConformance, reset_communication_restores_only_the_communication_area) {
  boot();
  write(0x6060, 0, 8, 1);
  write(0x6065, 0, 123, 4);
  write(0x1017, 0, 20, 2);
  send(nmt(NmtCommand::reset_communication, kNode));
  boot();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].data[0], 0x00);  // boot-up
  EXPECT_EQ(read(0x1017), 100u);    // back to its power-on value
  EXPECT_EQ(read(0x6060), 8u);      // the application area keeps its values
  EXPECT_EQ(read(0x6061), 8u);
  EXPECT_EQ(read(0x6065), 123u);
  send(nmt(NmtCommand::reset_node, kNode));
  boot();
  EXPECT_EQ(read(0x6060), 0u);  // reset node restores everything
  EXPECT_EQ(read(0x6065), 0u);
}

TEST_F(SimDriveConformance, a_fault_reset_sends_the_error_reset_emcy) {
  boot();
  out.clear();
  drive.inject(DriveFault::emcy, now, out);
  ASSERT_EQ(drive.state(), can::cia402::State::fault);
  write(0x6040, 0, can::cia402::kDisableVoltage, 2);
  const auto reply = send(sdo_download(kNode, {0x6040, 0}, can::cia402::kFaultReset, 2));
  EXPECT_EQ(drive.state(), can::cia402::State::switch_on_disabled);
  std::optional<Emcy> reset;
  for (const Frame& f : reply) {
    if (const auto e = decode_emcy(f)) reset = e;
  }
  ASSERT_TRUE(reset);
  EXPECT_EQ(reset->code, 0x0000);
  EXPECT_EQ(reset->error_register, 0);
  EXPECT_EQ(read(0x1001), 0u);
}

}  // namespace
}  // namespace rotrax::sim
