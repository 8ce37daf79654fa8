// Bitwise equality of grids and frames: the same size and the same bytes, so NaN equals NaN and
// nothing is merely close.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <variant>

#include "pipeline/core/grid.h"

namespace gridscan::testing {

template <typename T>
bool sameBits(const Grid<T>& a, const Grid<T>& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.bytes()) == 0;
}

inline bool sameBits(const FrameImage& a, const FrameImage& b) {
  return a.index() == b.index() &&
         std::visit(
             [&](const auto& x) { return sameBits(x, std::get<std::decay_t<decltype(x)>>(b)); }, a);
}

// EXPECTs sameBits, naming the first pixel that differs and how many do.
inline void expectSameBits(const Grid<float>& a, const Grid<float>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0, first = a.size();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) {
      ++differ;
      first = std::min(first, i);
    }
  EXPECT_EQ(differ, 0u) << what << ": first at pixel " << first << " (" << a[first] << " vs "
                        << b[first] << ")";
}

}  // namespace gridscan::testing
