// splat and atan2Approx: for V = float where simd.h includes this into namespace gridscan::detail
// (the row passes), and for V = HwyFloats where decode_kernel.cpp includes it into each Highway
// target's namespace. A template defined outside a target's namespace is not compiled for that
// target, and GCC inlines none of its code into one; hence no include guard.

template <typename V>
GRIDSCAN_DECODE_INLINE V splat(float x) {
  if constexpr (std::is_same_v<V, float>)
    return x;
  else
    return x - V{};  // x - 0 is x for every x (also -0), so GCC folds it to a broadcast
}

// atan2(y, x) in [-pi, pi] to within 1.2e-5 rad, signed as std::atan2 (atan2(-0, -1) = -pi);
// atan2(0, 0) is NaN.
template <typename V>
GRIDSCAN_DECODE_INLINE V atan2Approx(V y, V x) {
  const V zero{};
  const V ax = absValue(x), ay = absValue(y);
  const V big = larger(ay, ax), small = smaller(ay, ax);
  // 0 / 0 for atan2(0, 0): a pixel without modulation, which the masks remove anyway.
  const V t = small / big, s = t * t;
  // atan on [0, 1], an odd minimax polynomial of degree 9; the octant folds back by the selects and
  // the sign of y comes last.
  V r = t * (0.99986632f +
             s * (-0.33030470f + s * (0.18015894f + s * (-0.08515579f + s * 0.02084483f))));
  r = ifLess(ax, ay, kPi / 2 - r, r);
  r = ifLess(x, zero, kPi - r, r);
  return withSignOf(r, y);
}
