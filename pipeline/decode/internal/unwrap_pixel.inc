// Heterodyne, number-theoretic and Gray-code unwrapping of one pixel (or of a vector of pixels):
// for V = float where temporal_unwrap.h includes this into namespace gridscan::detail (the row
// passes), and for V = HwyFloats where decode_kernel.cpp includes it into each Highway target's
// namespace. A template defined outside a target's namespace is not compiled for that target, and
// GCC inlines none of its code into one; hence no include guard.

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

// The number-theoretic coordinate of one pixel, or of a vector, from its F wrapped phases in
// [-pi, pi]; NaN where the orders disagree. Step i joins period P_i to the modulus M of the
// periods before it: the rounded difference d of the fringe positions x_i - c is congruent to
// k M mod P_i, k the order of c in M (Chinese remainder), so k = d M^-1 mod P_i, computed rather
// than looked up: the same integers as a table indexed by d, without a gather, exact in float
// while the range (the product of the periods) is below 2^22, as the coordinates need anyway.
template <int F, typename V>
GRIDSCAN_DECODE_INLINE V numberTheoreticPixel(const NumberTheoreticPlan& p, const V (&phase)[F]) {
  const V zero{}, nan = splat<V>(std::numeric_limits<float>::quiet_NaN());
  V x[F];
#pragma GCC unroll 8
  for (int i = 0; i < F; ++i) {
    const V f = cycles(phase[i]);
    x[i] = p.period[i] * ifLess(f, zero, f + 1, f);
  }
  V c = x[0];
  MaskOf<V> ok = V{} == V{};
#pragma GCC unroll 8
  for (int i = 1; i < F; ++i) {
    const float period = p.period[i];
    const V d = x[i] - c, rounded = roundNearest(d);
    ok = ok & (absValue(d - rounded) <= splat<V>(p.order_tolerance));
    // d lies in (-M, P_i) for every coordinate; a rounded d of P_i or more (x_i a hair below P_i
    // read as P_i) is taken as P_i - 1, and one of -M or less (or NaN) has no order.
    const V product = smaller(rounded, splat<V>(period - 1)) * p.inverse_modulus[i];
    // product mod P_i, by a rounding that is half a unit from a tie for every integer product.
    const V order =
        product - period * roundNearest((product - 0.5f * (period - 1)) * p.inverse_period[i]);
    c += p.modulus[i] * ifLess(splat<V>(-p.modulus[i]), rounded, order, nan);
  }
  c = ifLess(splat<V>(p.wrap_above), c, c - p.range, c);
  V mean{}, unwrapped[F];
#pragma GCC unroll 8
  for (int i = 0; i < F; ++i) {
    unwrapped[i] = x[i] + p.period[i] * roundNearest((c - x[i]) * p.inverse_period[i]);
    mean += p.weight[i] * unwrapped[i];
  }
#pragma GCC unroll 8
  for (int i = 0; i < F; ++i) ok = ok & (absValue(unwrapped[i] - mean) <= splat<V>(p.tolerance[i]));
  return select(ok, mean, nan);
}

// The Gray code (pipeline/patterns/pattern_sequence.h; Zhang et al.), per pixel or per vector, in
// float, whose small integers it holds exactly. A Gray bit is 1 where its sample lies above the
// pixel's mean A `background`, and unclear where it lies within half the modulation B of it.

// One of the G Gray bits, most significant first, into the binary fringe order (which starts at
// 0, as `binary` and `unclear` do): each binary bit is the one before xor the Gray bit.
template <typename V>
GRIDSCAN_DECODE_INLINE void addGrayBit(V sample, V background, V modulation, V& order, V& binary,
                                       V& unclear) {
  const V zero{}, one = splat<V>(1);
  const V d = sample - background;
  binary = absValue(ifLess(zero, d, one, zero) - binary);
  order = order + order + binary;
  unclear = ifLess(absValue(d), 0.5f * modulation, one, unclear);
}

// The coordinate from the phase of the one period, the complementary bit's sample and what
// addGrayBit made of the G bits; NaN where a bit it relies on is unclear. Mid-period the G-bit
// order holds; near the period edges, where its bits change, the (G+1)-bit code's order of half
// periods, rounded to periods: order + (binary xor complementary bit), less one past 3/4 of the
// period. There the complementary bit must be clear, mid-period the G bits.
template <typename V>
GRIDSCAN_DECODE_INLINE V grayPixel(float period, V phase, V complementary, V background,
                                   V modulation, V order, V binary, V unclear) {
  const V zero{}, one = splat<V>(1), nan = splat<V>(std::numeric_limits<float>::quiet_NaN());
  const V d = complementary - background;
  const V edge_order = order + absValue(ifLess(zero, d, one, zero) - binary);
  const V edge_unclear = ifLess(absValue(d), 0.5f * modulation, one, zero);
  const V f = cycles(phase);
  const V x = period * ifLess(f, zero, f + 1, f);
  const V low = splat<V>(0.25f * period), high = splat<V>(0.75f * period);
  const V k = ifLess(x, low, edge_order, ifLess(high, x, edge_order - 1, order));
  const V vague = ifLess(x, low, edge_unclear, ifLess(high, x, edge_unclear, unclear));
  return ifLess(zero, vague, nan, x + period * k);
}
