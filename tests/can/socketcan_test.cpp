// SocketCan on interfaces that cannot be used: errors, not crashes, with the name in the message.
// (Real traffic is tested on vcan by the `vm` tests.)
#include "rotrax/can/socketcan.hpp"

#include <gtest/gtest.h>

namespace rotrax::can {
namespace {

TEST(SocketCan, a_missing_interface_is_an_error_code) {
  std::error_code ec;
  SocketCan s = SocketCan::open("rtxnone0", ec);
  EXPECT_TRUE(ec);
  EXPECT_FALSE(s.is_open());
}

TEST(SocketCan, the_throwing_open_names_the_interface_or_the_missing_kernel_support) {
  try {
    (void)SocketCan::open("rtxnone0");
    FAIL() << "expected an error";
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("rtxnone0") != std::string::npos || what.find("no SocketCAN") != std::string::npos) << what;
  }
}

TEST(SocketCan, names_longer_than_ifnamsiz_are_invalid) {
  std::error_code ec;
  (void)SocketCan::open("a-name-far-too-long-for-linux", ec);
  EXPECT_EQ(ec, std::errc::invalid_argument);
}

TEST(SocketCan, moved_from_socket_is_closed) {
  SocketCan a;
  SocketCan b = std::move(a);
  EXPECT_FALSE(a.is_open());  // NOLINT(bugprone-use-after-move): the moved-from state is specified
  EXPECT_FALSE(b.is_open());
}

}  // namespace
}  // namespace rotrax::can
