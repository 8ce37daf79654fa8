// NormalRng: fast, reproducible standard normal samples for sensor noise. SplitMix64 drives
// Marsaglia and Tsang's ziggurat (128 layers), which returns exact Gaussian tails; the layer index
// and the value take separate bits of each 64-bit draw, avoiding the correlation of the original.
#pragma once

#include <cstdint>

namespace gridscan::sim {

class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed) : state_(seed), tables_(&tables()) {}

  // SplitMix64 (Steele, Lea, Flood): passes BigCrush, one add and three multiply-xorshifts.
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

  float operator()() {
    const std::uint64_t r = next();
    const int layer = int(r & 127);
    const auto hz = std::int32_t(std::uint32_t(r >> 32));
    if (std::uint32_t(hz < 0 ? -std::int64_t(hz) : hz) < tables_->k[layer])
      return float(hz * tables_->w[layer]);
    return slow(hz, layer);
  }

  // Mixes two values into one seed, so (seed, index) pairs give independent streams.
  static std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    NormalRng rng(a ^ (b * 0xd1b54a32d192ed03ull + 0x8bb84b93962eacc9ull));
    return rng.next();
  }

 private:
  struct Tables {
    std::uint32_t k[128];
    double w[128];
    double f[128];
  };
  static const Tables& tables();
  float slow(std::int32_t hz, int layer);
  double uniform() { return double((next() >> 11) + 1) * 0x1p-53; }  // (0, 1]

  std::uint64_t state_;
  const Tables* tables_;  // looked up once, not per sample
};

}  // namespace gridscan::sim
