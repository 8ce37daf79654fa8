#include "sim/projector_light.h"

#include <cmath>

namespace gridscan::sim {

LightTable::LightTable(int extent, double blur_sigma_px)
    : extent_(extent), pad_(int(std::ceil(4 * blur_sigma_px)) + 1) {
  half_ = int(std::ceil((0.5 + 4 * blur_sigma_px) * kSubsamples));
  kernel_.resize(std::size_t(2 * half_ + 1));
  for (int q = -half_; q <= half_; ++q) {
    const double x = double(q) / kSubsamples;  // from the pixel centre, in pixels
    double w;
    if (blur_sigma_px == 0) {
      w = x >= -0.5 && x < 0.5 ? 1 : 0;
    } else {
      const double s = blur_sigma_px * std::sqrt(2.0);
      w = 0.5 * (std::erf((x + 0.5) / s) - std::erf((x - 0.5) / s));
    }
    kernel_[std::size_t(q + half_)] = float(w);
  }
}

void LightTable::build(const std::vector<float>& light, std::vector<float>& table) const {
  table.assign(std::size_t((extent_ + 2 * pad_) * kSubsamples + 1), 0.0f);
  for (int j = 0; j < extent_; ++j) {
    const float l = light[std::size_t(j)];
    if (l == 0) continue;
    // Pixel j's centre sits at an integer sample because kSubsamples is even.
    float* centre = table.data() + (j + pad_) * kSubsamples + kSubsamples / 2;
    for (int q = -half_; q <= half_; ++q) centre[q] += l * kernel_[std::size_t(q + half_)];
  }
}

double projectorLight(const ProjectorSpec& projector, double drive) {
  return projector.black_level + projector.contrast * std::pow(drive, projector.gamma);
}

std::vector<float> projectorLight(const ProjectorSpec& projector,
                                  const std::vector<std::uint16_t>& levels, int max_level) {
  std::vector<float> light(levels.size());
  for (std::size_t j = 0; j < levels.size(); ++j)
    light[j] = float(projectorLight(projector, double(levels[j]) / max_level));
  return light;
}

}  // namespace gridscan::sim
