#include "pipeline/merge/internal/normal_smoothing.h"

#include <cmath>
#include <vector>

namespace gridscan::detail {

void boxMean(Grid<float>& values, const NormalMap& where, int radius) {
  const int w = values.width(), h = values.height();
  // Running sums along the rows, then along the columns of those; in double, since each value is
  // added and later taken off again.
  Grid<float> row_sum(w, h, 0.0f), row_count(w, h, 0.0f);
  for (int v = 0; v < h; ++v) {
    double sum = 0, count = 0;
    const auto take = [&](int u, double sign) {
      if (u < 0 || u >= w || !where.valid(u, v)) return;
      sum += sign * values(u, v), count += sign;
    };
    for (int u = 0; u < radius; ++u) take(u, 1);
    for (int u = 0; u < w; ++u) {
      take(u + radius, 1);
      take(u - radius - 1, -1);
      row_sum(u, v) = float(sum), row_count(u, v) = float(count);
    }
  }
  // Down the columns a row at a time, all columns side by side, so that the memory is read in
  // order.
  std::vector<double> sum(std::size_t(w), 0.0), count(std::size_t(w), 0.0);
  const auto take = [&](int v, double sign) {
    if (v < 0 || v >= h) return;
    for (int u = 0; u < w; ++u)
      sum[std::size_t(u)] += sign * row_sum(u, v), count[std::size_t(u)] += sign * row_count(u, v);
  };
  for (int v = 0; v < radius; ++v) take(v, 1);
  for (int v = 0; v < h; ++v) {
    take(v + radius, 1);
    take(v - radius - 1, -1);
    for (int u = 0; u < w; ++u)
      if (where.valid(u, v)) values(u, v) = float(sum[std::size_t(u)] / count[std::size_t(u)]);
  }
}

NormalMap smoothNormals(const NormalMap& normals, int radius) {
  NormalMap smooth = normals;
  boxMean(smooth.x, normals, radius);
  boxMean(smooth.y, normals, radius);
  boxMean(smooth.z, normals, radius);
  for (std::size_t i = 0; i < smooth.x.size(); ++i) {
    const float norm = std::sqrt(smooth.x[i] * smooth.x[i] + smooth.y[i] * smooth.y[i] +
                                 smooth.z[i] * smooth.z[i]);
    smooth.x[i] /= norm, smooth.y[i] /= norm, smooth.z[i] /= norm;
  }
  return smooth;
}

}  // namespace gridscan::detail
