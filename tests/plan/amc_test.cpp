// CMU AMC reader: the dance root keyframes equal the reference waypoints (seq 2 of
// spline_bezier_waypoints.csv: 0-based frames 441 + 21 k, R = Rz Ry Rx in degrees).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "rotrax/plan/amc.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

std::string dance() { return test::data_path("mocap/131_04-dance.amc"); }

TEST(Amc, root_keyframes_equal_the_reference_waypoints) {
  AmcSelection sel;
  sel.every = 21;
  sel.first = 441;
  sel.count = 8;
  const auto wp = read_amc_waypoints(dance(), sel);
  const auto ref = test::reference_waypoints(2);
  ASSERT_EQ(wp.size(), ref.size());
  for (std::size_t i = 0; i < wp.size(); ++i) {
    EXPECT_LT(test::sign_free_distance(wp[i].q, ref[i]), 1e-12) << i;
    EXPECT_DOUBLE_EQ(*wp[i].t, 21.0 * static_cast<double>(i) / 120.0);
    EXPECT_THAT(wp[i].origin, HasSubstr("131_04-dance.amc:"));
  }
}

TEST(Amc, whole_file_gives_one_waypoint_per_taken_frame) {
  AmcSelection sel;
  sel.every = 20;
  const auto wp = read_amc_waypoints(test::data_path("mocap/09_06-run.amc"), sel);
  EXPECT_EQ(wp.size(), 8u);  // frames 0, 20, ..., 140 of 141
  sel.bone = "lfemur";
  EXPECT_EQ(read_amc_waypoints(test::data_path("mocap/09_06-run.amc"), sel).size(), 8u);
}

TEST(Amc, bad_selections_are_refused_with_the_file_line) {
  AmcSelection sel;
  sel.bone = "rtibia";  // one dof
  EXPECT_THAT([&] { (void)read_amc_waypoints(dance(), sel); },
              ::testing::ThrowsMessage<AmcError>(HasSubstr("has 1 values, expected 3")));
  sel.bone = "nose";
  EXPECT_THROW((void)read_amc_waypoints(dance(), sel), AmcError);
  sel.bone = "root";
  sel.first = 5000;
  EXPECT_THAT([&] { (void)read_amc_waypoints(dance(), sel); },
              ::testing::ThrowsMessage<AmcError>(HasSubstr("gives 0 waypoints")));
  EXPECT_THROW((void)read_amc_waypoints(test::data_path("mocap/none.amc"), AmcSelection{}), AmcError);
}

}  // namespace
}  // namespace rotrax
