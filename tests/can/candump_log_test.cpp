// candump log lines: "(seconds.micros) iface ID#DATA" as `candump -L` writes them.
#include "rotrax/can/candump_log.hpp"

#include <linux/can/error.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace rotrax::can {
namespace {

std::string line(const Frame& f, std::int64_t ns, std::string_view iface = "vcan0") {
  char b[kCandumpLineMax];
  return std::string(b, format_candump(f, ns, iface, b));
}

TEST(CandumpLog, standard_frame_has_three_hex_digits_and_microseconds) {
  Frame f;
  f.id = 0x203;
  f.len = 6;
  f.data = {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(line(f, 1'700'000'000'123'456'789), "(1700000000.123456) vcan0 203#0F00FEFFFFFF");
}

TEST(CandumpLog, empty_extended_remote_and_error_frames) {
  Frame sync;
  sync.id = 0x080;
  EXPECT_EQ(line(sync, 5'000'001'000), "(5.000001) vcan0 080#");
  Frame ext;
  ext.id = 0x1ABCDE;
  ext.extended = true;
  ext.len = 1;
  ext.data[0] = 0x7F;
  EXPECT_EQ(line(ext, 0), "(0.000000) vcan0 001ABCDE#7F");
  Frame rtr;
  rtr.id = 0x701;
  rtr.rtr = true;
  EXPECT_EQ(line(rtr, 0), "(0.000000) vcan0 701#R");
  const Frame err = make_error_frame(CAN_ERR_BUSOFF);
  EXPECT_EQ(line(err, 0), "(0.000000) vcan0 20000040#0000000000000000");
}

TEST(CandumpLog, file_gets_one_line_per_frame) {
  const auto path = std::filesystem::temp_directory_path() / "rotrax_candump_log_test.log";
  {
    CandumpLog log(path.string(), "can1");
    Frame f;
    f.id = 0x080;
    log.write(f, 1'000'000'000);
    log.write(f, 2'000'000'000);
  }
  std::ifstream in(path);
  std::string a, b, c;
  std::getline(in, a);
  std::getline(in, b);
  EXPECT_EQ(a, "(1.000000) can1 080#");
  EXPECT_EQ(b, "(2.000000) can1 080#");
  EXPECT_FALSE(std::getline(in, c));
  std::filesystem::remove(path);
}

TEST(CandumpLog, unwritable_path_names_the_file) {
  try {
    CandumpLog log("/nonexistent-dir/x.log", "can0");
    FAIL() << "expected an error";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.log"), std::string::npos);
  }
}

}  // namespace
}  // namespace rotrax::can
