// LightTable: the projector's light along a pattern's axis, as the camera sees it: each projector
// pixel's drive value through the light curve (black_level + contrast * drive^gamma), the pixel's
// square footprint convolved with the defocus Gaussian, sampled every 1/kSubsamples pixel. A
// camera pixel then reads it by linear interpolation at its projector coordinate, which is all
// the per-pattern work there is.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/rig_spec.h"

namespace gridscan::sim {

class LightTable {
 public:
  static constexpr int kSubsamples = 16;

  // For a projector axis of `extent` pixels and the projector's blur.
  LightTable(int extent, double blur_sigma_px);

  // The light of each projector pixel along the axis -> the tabulated, blurred light.
  void build(const std::vector<float>& light, std::vector<float>& table) const;
  // The table position of projector coordinate c (pixel centres at integers) is c * kSubsamples +
  // offset(); any c in [-0.5, extent - 0.5] reads inside the table.
  float offset() const { return float((pad_ + 0.5) * kSubsamples); }
  int extent() const { return extent_; }

  static float at(const float* table, float position) {
    const int i = int(position);
    const float f = position - float(i);
    return table[i] + f * (table[i + 1] - table[i]);
  }

 private:
  int extent_;
  int pad_;                    // projector pixels of table beyond each end, for the blur
  int half_;                   // kernel half-width, in samples
  std::vector<float> kernel_;  // a pixel's footprint after blur, at offsets -half_..half_ samples
};

// The light curve for a drive value in [0, 1].
double projectorLight(const ProjectorSpec& projector, double drive);
// The light of each projector pixel along pattern levels 0..max_level.
std::vector<float> projectorLight(const ProjectorSpec& projector,
                                  const std::vector<std::uint16_t>& levels, int max_level);

}  // namespace gridscan::sim
