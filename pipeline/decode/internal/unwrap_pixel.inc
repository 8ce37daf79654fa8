// Heterodyne unwrapping of one pixel (or of a vector of pixels): for V = float where
// temporal_unwrap.h includes this into namespace gridscan::detail (the row passes), and for V =
// HwyFloats where decode_kernel.cpp includes it into each Highway target's namespace. A template
// defined outside a target's namespace is not compiled for that target, and GCC inlines none of its
// code into one; hence no include guard.

// Fraction of a cycle in [-0.5, 0.5] from a phase in [-pi, pi], of one pixel or of a vector.
template <typename V>
GRIDSCAN_DECODE_INLINE V cycles(V phase) {
  return phase * (1.0f / kTwoPi);
}

// The heterodyne coordinate of one pixel, or of a vector (V = HwyFloats), from its F wrapped
// phases in [-pi, pi]; NaN where a level's orders disagree.
template <int F, typename V>
GRIDSCAN_DECODE_INLINE V heterodynePixel(const HeterodynePlan& p, const V (&phase)[F]) {
  const float top = p.period[F - 1][0];
  V f[F][F];
  // The loops over levels and frequencies unroll (F is a constant), so that in a row loop only the
  // loop over pixels is left, and it vectorises.
#pragma GCC unroll 8
  for (int i = 0; i < F; ++i) f[0][i] = cycles(phase[i]);
#pragma GCC unroll 8
  for (int l = 1; l < F; ++l)
#pragma GCC unroll 8
    for (int i = 0; i < F - l; ++i) {
      const V d = f[l - 1][i] - f[l - 1][i + 1];
      f[l][i] = minusNearest(d);
    }
  const V f_top = f[F - 1][0];
  V estimate = top * (f_top - roundNearest(f_top - p.top_shift));
  MaskOf<V> ok = V{} == V{};
#pragma GCC unroll 8
  for (int l = F - 2; l >= 0; --l) {
    V n[F];
    V mean{};
#pragma GCC unroll 8
    for (int i = 0; i < F - l; ++i) {
      n[i] = roundNearest(estimate * p.inverse_period[l][i] - f[l][i]) + f[l][i];
      mean += p.weight[l][i] * n[i];
    }
    const V tolerance = splat<V>(p.tolerance[l]);
#pragma GCC unroll 8
    for (int i = 0; i < F - l; ++i)
      ok = ok & (absValue(n[i] - mean * p.inverse_period[l][i]) <= tolerance);
    estimate = mean;
  }
  return select(ok, estimate, splat<V>(std::numeric_limits<float>::quiet_NaN()));
}
