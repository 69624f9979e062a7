// The candump log off the loop thread (issue 11 item 5): write() only queues into a fixed ring
// drained by the log's own thread; a full ring drops and counts, never blocks; the cyclic calls of
// CanBackend with a log open and a fault latching in the cycle do not allocate (the fault text is
// formatted later, in last_error()).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/alloc_counter.hpp"
#include "can_fixture.hpp"
#include "rotrax/can/candump_log.hpp"

namespace rotrax::can::test {
namespace {

std::vector<std::string> lines_of(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

Frame frame_with_id(std::uint32_t id) {
  Frame f;
  f.id = id;
  return f;
}

TEST(CandumpRing, a_full_ring_drops_and_counts_the_frames_it_cannot_take) {
  const auto path = std::filesystem::temp_directory_path() / "rotrax_candump_ring_full.log";
  {
    // The drain thread sleeps an hour first: nothing leaves the ring until the destructor.
    CandumpLog log(path.string(), "can0", 4, std::chrono::hours(1));
    ASSERT_EQ(log.capacity(), 4u);
    int accepted = 0;
    for (std::uint32_t id = 0x100; id < 0x10A; ++id) accepted += log.write(frame_with_id(id), 0) ? 1 : 0;
    EXPECT_EQ(accepted, 4);
    EXPECT_EQ(log.dropped(), 6u);
    EXPECT_EQ(log.queued(), 4u);
  }
  const auto lines = lines_of(path);
  ASSERT_EQ(lines.size(), 4u);  // the first four, in order; the destructor drained them
  EXPECT_EQ(lines[0], "(0.000000) can0 100#");
  EXPECT_EQ(lines[3], "(0.000000) can0 103#");
  std::filesystem::remove(path);
}

TEST(CandumpRing, the_drain_thread_writes_while_the_log_is_open_and_flush_waits_for_it) {
  const auto path = std::filesystem::temp_directory_path() / "rotrax_candump_ring_flush.log";
  CandumpLog log(path.string(), "can0", 2, std::chrono::hours(1));
  // More frames than the ring holds, with a flush after each: the drain thread empties it each time.
  for (std::uint32_t id = 0x200; id < 0x205; ++id) {
    ASSERT_TRUE(log.write(frame_with_id(id), 0));
    log.flush();
  }
  const auto lines = lines_of(path);  // read while open
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[4], "(0.000000) can0 204#");
  EXPECT_EQ(log.dropped(), 0u);
}

// Issue 16.4: a failed write is counted, never ignored. /dev/full takes the open and fails every
// write (ENOSPC); the stdio buffer hides that until the flush, which must then report it.
TEST(CandumpRing, writes_to_a_full_device_are_counted_as_failed) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  CandumpLog log("/dev/full", "can0", 8, std::chrono::hours(1));
  for (std::uint32_t id = 0x300; id < 0x304; ++id) ASSERT_TRUE(log.write(frame_with_id(id), 0));
  EXPECT_EQ(log.write_errors(), 0u);  // nothing written yet: the drain thread sleeps
  log.flush();
  EXPECT_GT(log.write_errors(), 0u);
}

TEST(CandumpRing, a_log_written_in_full_has_no_write_errors) {
  const auto path = std::filesystem::temp_directory_path() / "rotrax_candump_ring_ok.log";
  {
    CandumpLog log(path.string(), "can0", 8, std::chrono::hours(1));
    for (std::uint32_t id = 0x300; id < 0x304; ++id) ASSERT_TRUE(log.write(frame_with_id(id), 0));
    log.flush();
    EXPECT_EQ(log.write_errors(), 0u);
  }
  EXPECT_EQ(lines_of(path).size(), 4u);
  std::filesystem::remove(path);
}

TEST_F(CanBusTest, cycles_with_a_log_and_a_latching_fault_do_not_allocate) {
  add_drive(1);
  add_drive(2);
  const auto path = std::filesystem::temp_directory_path() / "rotrax_candump_ring_alloc.log";
  CanConfig c = config_for({joint("a", 1), joint("b", 2)});
  c.log_path = path.string();
  auto b = make_backend(c, {"a", "b"});
  b->activate();
  hal::Feedback fb;
  Setpoint sp;
  sp.joint_count = 2;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok);  // warm-up
  const std::size_t before = rotrax::test::allocations();
  ASSERT_GT(before, 0u) << "the counting operator new is not in use";
  for (int k = 0; k < 100; ++k) {
    sp.joint_pos = {0.001 * k, -0.001 * k};
    ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok);
  }
  sp.joint_pos[1] = 1e9;  // outside int32 counts: target_range latches inside write()
  EXPECT_EQ(b->write(now(), sp), hal::Status::device_fault);
  (void)b->read(now(), fb);
  EXPECT_EQ(rotrax::test::allocations() - before, 0u);
  EXPECT_EQ(b->fault(), CanFault::target_range);
  EXPECT_NE(b->last_error().find("node 2 (joint 'b'): command 1e+09 is outside the int32 counts"), std::string::npos)
      << b->last_error();
  b->deactivate();
  bool found = false;
  for (const auto& [k, v] : b->counters()) {
    if (k == "can_log_dropped") {
      found = true;
      EXPECT_EQ(v, 0.0);
    }
  }
  EXPECT_TRUE(found);
  b.reset();
  EXPECT_GT(lines_of(path).size(), 150u);  // bring-up, 150 cycles of RPDOs + SYNC, the stop
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rotrax::can::test
