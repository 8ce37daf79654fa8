// Checking error messages in tests: what a call throws, and whether a message says something.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan::testing {

// The message of the gridscan::Error that `f` throws, or "no error".
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace gridscan::testing

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)
