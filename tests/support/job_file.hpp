// Test support: a job file written per test (named after the running test) and loaded, for tests
// of one config section. The file is `head` followed by the lines under test.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "rotrax/config/job.hpp"

namespace rotrax::test {

class JobFileTest : public ::testing::Test {
 protected:
  // folder: below <build>/tests; head: the job file up to the section under test.
  JobFileTest(std::string folder, std::string head) : folder_(std::move(folder)), head_(std::move(head)) {}

  std::filesystem::path write(const std::string& lines) const {
    const auto dir = std::filesystem::path(ROTRAX_BINARY_DIR) / "tests" / folder_;
    std::filesystem::create_directories(dir);
    const auto p = dir / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".yaml");
    std::ofstream(p) << head_ << lines;
    return p;
  }
  // The ConfigError message loading head + lines gives, or "no error".
  std::string error_of(const std::string& lines) const {
    try {
      (void)load_job(write(lines));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }

 private:
  std::string folder_;
  std::string head_;
};

}  // namespace rotrax::test
