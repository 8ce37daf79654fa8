#include "clients/cli/depth_error.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gridscan::cli {

DepthError depthError(const Grid<float>& decoded, const Grid<float>& truth) {
  DepthError e;
  std::vector<double> errors;
  double sum2 = 0;
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    const bool d = !std::isnan(decoded[i]), t = !std::isnan(truth[i]);
    if (d && t) {
      const double error = 1e3 * std::abs(double(decoded[i]) - double(truth[i]));
      errors.push_back(error);
      sum2 += error * error;
    }
    e.decoded_only += d && !t;
    e.truth_only += t && !d;
  }
  e.both = errors.size();
  if (errors.empty()) return e;
  e.rms_um = std::sqrt(sum2 / double(errors.size()));
  const std::size_t at = std::min(errors.size() - 1, std::size_t(0.99 * double(errors.size())));
  std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(at), errors.end());
  e.p99_um = errors[at];
  e.max_um = *std::max_element(errors.begin() + std::ptrdiff_t(at), errors.end());
  return e;
}

}  // namespace gridscan::cli
