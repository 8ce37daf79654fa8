// GridMesh: triangles over a patch's pixels. A vertex is a pixel index (v * width + u) of the patch
// it was made from, so the mesh stores no coordinates: points come from the patch's depth and rays.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace gridscan {

struct GridMesh {
  int width = 0;  // of the patch the indices refer to
  int height = 0;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from the camera
};

}  // namespace gridscan
