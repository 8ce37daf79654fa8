// A fresh directory for the running test, so that what a test leaves behind (a temporary file that
// should be gone) is easy to spot.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/test_environment.h"

namespace gridscan::testing {

// tmpDir()/<suite>.<test>, emptied and created.
inline std::filesystem::path freshTestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      tmpDir() / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace gridscan::testing
