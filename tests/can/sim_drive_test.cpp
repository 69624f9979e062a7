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
  // Map RPDO1 / TPDO1 as rotrax does and start.
  for (const Frame& f : {sdo_download(kNode, {0x1600, 0}, 0, 1), sdo_download(kNode, {0x1600, 1}, mapping_entry(0x6040, 0, 16), 4),
                         sdo_download(kNode, {0x1600, 2}, mapping_entry(0x607A, 0, 32), 4), sdo_download(kNode, {0x1600, 0}, 2, 1),
                         sdo_download(kNode, {0x1400, 1}, rpdo_id(1, kNode), 4), sdo_download(kNode, {0x1A00, 0}, 0, 1),
                         sdo_download(kNode, {0x1A00, 1}, mapping_entry(0x6041, 0, 16), 4),
                         sdo_download(kNode, {0x1A00, 2}, mapping_entry(0x6064, 0, 32), 4), sdo_download(kNode, {0x1A00, 0}, 2, 1),
                         sdo_download(kNode, {0x1800, 1}, tpdo_id(1, kNode), 4), sdo_download(kNode, {0x6060, 0}, 8, 1)}) {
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

}  // namespace
}  // namespace rotrax::sim
