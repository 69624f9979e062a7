// One source of truth for defaults: README "Controller defaults" against ControllerConfig{} and
// against what load_job gives for absent keys (issue 16 item 7). A drift fails here.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "rotrax/config/job.hpp"

namespace {

namespace fs = std::filesystem;

std::string readme() {
  std::ifstream in(std::string(ROTRAX_SOURCE_DIR) + "/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The default column of the README row for `key`, or "" when there is none.
std::string documented(const std::string& key) {
  const std::string text = readme();
  const std::regex row("\\| `" + key + "` \\| ([^ |]+) \\|");
  std::smatch m;
  return std::regex_search(text, m, row) ? m[1].str() : std::string();
}

double number(const std::string& key) {
  const std::string d = documented(key);
  EXPECT_FALSE(d.empty()) << key << " is not in the README table";
  return d.empty() ? -1.0 : std::stod(d);
}

rotrax::JobConfig load(const std::string& tail) {
  const fs::path p = fs::path(::testing::TempDir()) / ("rotrax_defaults_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << "trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0]}\n    - {t: 1, quat: [1, 0, 0, 0]}\n"
                   << tail;
  return rotrax::load_job(p);
}

TEST(DocsDefaults, readme_controller_defaults_are_the_codes) {
  const rotrax::ControllerConfig c;
  EXPECT_EQ(number("controller.path_tolerance"), c.path_tolerance[0]);
  EXPECT_EQ(number("controller.goal_tolerance"), c.goal_tolerance[0]);
  EXPECT_EQ(number("controller.goal_time"), c.goal_time);
  EXPECT_EQ(number("controller.start_tolerance"), c.start_tolerance[0]);
  EXPECT_EQ(number("controller.watchdog_cycles"), c.watchdog_cycles);
  EXPECT_EQ(number("controller.stop.deceleration"), c.stop_deceleration);
  EXPECT_EQ(number("controller.target_timeout"), c.target_timeout);
  EXPECT_EQ(number("controller.stop.hold_time"), c.stop_hold_time);
  EXPECT_EQ(number("controller.realtime.priority"), c.realtime.priority);
  EXPECT_EQ(documented("controller.realtime.enabled"), c.realtime.enabled ? "true" : "false");
}

TEST(DocsDefaults, absent_keys_load_as_the_documented_defaults) {
  const rotrax::JobConfig job = load("");
  EXPECT_EQ(job.controller.goal_tolerance[0], number("controller.goal_tolerance"));
  EXPECT_EQ(job.controller.goal_time, number("controller.goal_time"));
  EXPECT_FALSE(job.controller.realtime.enabled);
}

TEST(DocsDefaults, a_realtime_section_without_enabled_does_not_turn_real_time_on) {
  EXPECT_FALSE(load("controller:\n  realtime:\n    priority: 50\n").controller.realtime.enabled);
  EXPECT_FALSE(load("controller:\n  realtime: {}\n").controller.realtime.enabled);
  EXPECT_TRUE(load("controller:\n  realtime: {enabled: true}\n").controller.realtime.enabled);
}

// The example job's comment says which of its values are the defaults; they must be.
TEST(DocsDefaults, example_job_values_marked_default_are_the_defaults) {
  std::ifstream in(std::string(ROTRAX_SOURCE_DIR) + "/config/gimbal_pan_tilt.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const rotrax::ControllerConfig c;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("goal_tolerance: ([0-9.]+) +# \\(default\\)")));
  EXPECT_EQ(std::stod(m[1]), c.goal_tolerance[0]);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("goal_time: ([0-9.]+) +# \\(default\\)")));
  EXPECT_EQ(std::stod(m[1]), c.goal_time);
}

}  // namespace
