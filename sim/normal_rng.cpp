#include "sim/normal_rng.h"

#include <cmath>

namespace gridscan::sim {
namespace {

constexpr double kTailStart = 3.442619855899;  // r: where the base layer's tail begins

}  // namespace

// The tables of Marsaglia and Tsang, "The Ziggurat Method for Generating Random Variables" (2000).
const NormalRng::Tables& NormalRng::tables() {
  static const Tables tables = [] {
    Tables t;
    const double m = 2147483648.0, v = 9.91256303526217e-3;
    double dn = kTailStart, tn = dn;
    const double q = v / std::exp(-0.5 * dn * dn);
    t.k[0] = std::uint32_t(dn / q * m);
    t.k[1] = 0;
    t.w[0] = q / m;
    t.w[127] = dn / m;
    t.f[0] = 1;
    t.f[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2 * std::log(v / dn + std::exp(-0.5 * dn * dn)));
      t.k[i + 1] = std::uint32_t(dn / tn * m);
      tn = dn;
      t.f[i] = std::exp(-0.5 * dn * dn);
      t.w[i] = dn / m;
    }
    return t;
  }();
  return tables;
}

float NormalRng::slow(std::int32_t hz, int layer) {
  const Tables& t = *tables_;
  while (true) {
    const double x = hz * t.w[layer];
    if (layer == 0) {  // the tail beyond r, by Marsaglia's exponential method
      double tail, y;
      do {
        tail = -std::log(uniform()) / kTailStart;
        y = -std::log(uniform());
      } while (y + y < tail * tail);
      return float(hz > 0 ? kTailStart + tail : -kTailStart - tail);
    }
    if (t.f[layer] + uniform() * (t.f[layer - 1] - t.f[layer]) < std::exp(-0.5 * x * x))
      return float(x);
    const std::uint64_t r = next();
    layer = int(r & 127);
    hz = std::int32_t(std::uint32_t(r >> 32));
    if (std::uint32_t(hz < 0 ? -std::int64_t(hz) : hz) < t.k[layer]) return float(hz * t.w[layer]);
  }
}

}  // namespace gridscan::sim
