// CANopen codec: byte layouts from CiA 301 (COB-IDs of the predefined connection set, NMT,
// heartbeat, EMCY, expedited SDO command specifiers) and the CSP PDO layouts rotrax maps.
#include "rotrax/can/canopen.hpp"

#include <gtest/gtest.h>

namespace rotrax::can::canopen {
namespace {

std::array<std::uint8_t, 8> bytes(std::initializer_list<std::uint8_t> b) {
  std::array<std::uint8_t, 8> a{};
  std::copy(b.begin(), b.end(), a.begin());
  return a;
}

TEST(CanopenCodec, cob_ids_follow_the_predefined_connection_set) {
  EXPECT_EQ(emcy_id(3), 0x083u);
  EXPECT_EQ(tpdo_id(1, 3), 0x183u);
  EXPECT_EQ(tpdo_id(2, 3), 0x283u);
  EXPECT_EQ(tpdo_id(4, 127), 0x4FFu);
  EXPECT_EQ(rpdo_id(1, 3), 0x203u);
  EXPECT_EQ(rpdo_id(4, 1), 0x501u);
  EXPECT_EQ(sdo_response_id(3), 0x583u);
  EXPECT_EQ(sdo_request_id(3), 0x603u);
  EXPECT_EQ(heartbeat_id(3), 0x703u);
  EXPECT_FALSE(valid_node(0));
  EXPECT_FALSE(valid_node(128));
  EXPECT_TRUE(valid_node(127));
}

TEST(CanopenCodec, nmt_frame_is_command_then_node_and_round_trips) {
  const Frame f = nmt(NmtCommand::reset_node, 5);
  EXPECT_EQ(f.id, 0x000u);
  EXPECT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0x81);
  EXPECT_EQ(f.data[1], 5);
  const auto d = decode_nmt(nmt(NmtCommand::start, 0));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->command, NmtCommand::start);
  EXPECT_EQ(d->node, 0);
  Frame bad = f;
  bad.data[0] = 0x03;
  EXPECT_FALSE(decode_nmt(bad));
}

TEST(CanopenCodec, sync_is_an_empty_frame_on_0x080) {
  const Frame f = sync();
  EXPECT_EQ(f.id, 0x080u);
  EXPECT_EQ(f.len, 0);
  EXPECT_TRUE(is_sync(f));
  Frame counter = f;
  counter.len = 1;
  EXPECT_FALSE(is_sync(counter));
}

TEST(CanopenCodec, heartbeat_carries_the_nmt_state_byte) {
  EXPECT_EQ(heartbeat(3, NmtState::boot_up).data[0], 0x00);
  EXPECT_EQ(heartbeat(3, NmtState::stopped).data[0], 0x04);
  EXPECT_EQ(heartbeat(3, NmtState::operational).data[0], 0x05);
  EXPECT_EQ(heartbeat(3, NmtState::pre_operational).data[0], 0x7F);
  const auto h = decode_heartbeat(heartbeat(42, NmtState::operational));
  ASSERT_TRUE(h);
  EXPECT_EQ(h->node, 42);
  EXPECT_EQ(h->state, NmtState::operational);
  Frame odd = heartbeat(3, NmtState::operational);
  odd.data[0] = 0x06;
  EXPECT_FALSE(decode_heartbeat(odd));
  odd = heartbeat(3, NmtState::operational);
  odd.len = 2;
  EXPECT_FALSE(decode_heartbeat(odd));
}

TEST(CanopenCodec, emcy_is_little_endian_code_register_and_five_vendor_bytes) {
  Emcy e;
  e.node = 3;
  e.code = 0x2310;
  e.error_register = 0x03;
  e.manufacturer[4] = 0xAB;
  const Frame f = emcy(e);
  EXPECT_EQ(f.id, 0x083u);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data, bytes({0x10, 0x23, 0x03, 0, 0, 0, 0, 0xAB}));
  const auto d = decode_emcy(f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->node, 3);
  EXPECT_EQ(d->code, 0x2310);
  EXPECT_EQ(d->manufacturer[4], 0xAB);
  EXPECT_EQ(emcy_class(0x2310), "current");
  EXPECT_EQ(emcy_class(0x8611), "following error");
  Frame sync_frame = sync();
  EXPECT_FALSE(decode_emcy(sync_frame));
}

TEST(CanopenCodec, expedited_download_command_byte_encodes_the_size) {
  const Frame four = sdo_download(3, {0x607A, 0}, 0x11223344, 4);
  EXPECT_EQ(four.id, 0x603u);
  EXPECT_EQ(four.data, bytes({0x23, 0x7A, 0x60, 0x00, 0x44, 0x33, 0x22, 0x11}));
  EXPECT_EQ(sdo_download(3, {0x1017, 0}, 100, 2).data, bytes({0x2B, 0x17, 0x10, 0x00, 100, 0, 0, 0}));
  // A one-byte object keeps only the low byte (-3 as int8 = 0xFD).
  EXPECT_EQ(sdo_download(3, {0x60C2, 2}, 0xFFFFFFFD, 1).data, bytes({0x2F, 0xC2, 0x60, 0x02, 0xFD, 0, 0, 0}));
  EXPECT_EQ(sdo_upload(3, {0x6061, 0}).data, bytes({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}));
}

TEST(CanopenCodec, sdo_responses_decode_with_their_kind_and_value) {
  const auto ack = decode_sdo(sdo_download_ack(3, {0x6060, 0}));
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->kind, SdoKind::download_ack);
  EXPECT_EQ(ack->node, 3);
  EXPECT_EQ(ack->at, (ObjectAddress{0x6060, 0}));
  const Frame reply = sdo_upload_reply(3, {0x6061, 0}, 8, 1);
  EXPECT_EQ(reply.data[0], 0x4F);  // scs 2, n = 3 unused bytes, expedited, size indicated
  const auto up = decode_sdo(reply);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->kind, SdoKind::upload_reply);
  EXPECT_EQ(up->value, 8u);
  EXPECT_EQ(up->size, 1);
  const Frame abort = sdo_abort(3, {0x6060, 0}, abort_code::value_range, true);
  EXPECT_EQ(abort.id, 0x583u);
  EXPECT_EQ(abort.data, bytes({0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}));
  const auto a = decode_sdo(abort);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->kind, SdoKind::abort);
  EXPECT_EQ(a->value, 0x06090030u);
  EXPECT_EQ(abort_text(0x06090030), "invalid value for parameter");
  EXPECT_EQ(abort_text(0x12345678), "unknown abort code");
}

TEST(CanopenCodec, requests_decode_on_the_server_side) {
  const auto d = decode_sdo(sdo_download(7, {0x1600, 1}, 0x60400010, 4));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, SdoKind::download);
  EXPECT_EQ(d->node, 7);
  EXPECT_EQ(d->value, 0x60400010u);
  EXPECT_EQ(d->size, 4);
  const auto u = decode_sdo(sdo_upload(7, {0x6064, 0}));
  ASSERT_TRUE(u);
  EXPECT_EQ(u->kind, SdoKind::upload);
}

TEST(CanopenCodec, segmented_transfers_and_short_frames_are_rejected) {
  Frame seg = sdo_download(3, {0x1008, 0}, 0, 4);
  seg.data[0] = 0x21;  // initiate segmented download (e = 0)
  EXPECT_FALSE(decode_sdo(seg));
  Frame short_frame = sdo_download_ack(3, {0x6060, 0});
  short_frame.len = 4;
  EXPECT_FALSE(decode_sdo(short_frame));
  Frame other = sdo_download_ack(3, {0x6060, 0});
  other.id = 0x183;
  EXPECT_FALSE(decode_sdo(other));
}

TEST(CanopenCodec, csp_pdos_pack_controlword_and_target_little_endian) {
  const Frame r = rpdo1(3, {0x000F, -2});
  EXPECT_EQ(r.id, 0x203u);
  EXPECT_EQ(r.len, 6);
  EXPECT_EQ(r.data, bytes({0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF}));
  const auto back = decode_rpdo1(r, 3);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->controlword, 0x000F);
  EXPECT_EQ(back->target, -2);
  EXPECT_FALSE(decode_rpdo1(r, 4));
  const Frame t = tpdo1(3, {0x0627, 0x01020304});
  EXPECT_EQ(t.id, 0x183u);
  EXPECT_EQ(t.data, bytes({0x27, 0x06, 0x04, 0x03, 0x02, 0x01}));
  const auto s = decode_tpdo1(t, 3);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->statusword, 0x0627);
  EXPECT_EQ(s->position, 0x01020304);
  Frame wrong_len = t;
  wrong_len.len = 8;
  EXPECT_FALSE(decode_tpdo1(wrong_len, 3));
  EXPECT_EQ(*decode_rpdo2(rpdo2(3, -1000), 3), -1000);
  EXPECT_EQ(*decode_tpdo2(tpdo2(3, 123456), 3), 123456);
  EXPECT_EQ(mapping_entry(0x607A, 0, 32), 0x607A0020u);
}

TEST(CanopenCodec, interpolation_period_uses_the_smallest_mantissa_that_is_exact) {
  const auto ms = interpolation_period(1e-3);
  ASSERT_TRUE(ms);
  EXPECT_EQ(ms->mantissa, 1);
  EXPECT_EQ(ms->exponent, -3);
  const auto p25 = interpolation_period(2.5e-3);
  ASSERT_TRUE(p25);
  EXPECT_EQ(p25->mantissa, 25);
  EXPECT_EQ(p25->exponent, -4);
  EXPECT_DOUBLE_EQ(seconds(*p25), 2.5e-3);
  EXPECT_FALSE(interpolation_period(1.0 / 3.0));  // 0.333... s has no exact mantissa/exponent
  EXPECT_FALSE(interpolation_period(0.0));
  EXPECT_FALSE(interpolation_period(1000.0));
}

}  // namespace
}  // namespace rotrax::can::canopen
