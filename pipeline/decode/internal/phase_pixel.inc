// The phase sums of one pixel (or of a vector of pixels) and the masks on them: for V = float where
// phase_shift.h includes this into namespace gridscan::detail (the row passes), and for V =
// HwyFloats where decode_kernel.cpp includes it into each Highway target's namespace. A template
// defined outside a target's namespace is not compiled for that target, and GCC inlines none of its
// code into one; hence no include guard.

// acc += x * w for a constant w, as an add, a subtraction or nothing where w is 1, -1 or 0.
template <float W, typename V>
GRIDSCAN_DECODE_INLINE void addScaled(V& acc, V x) {
  if constexpr (W == 1.0f)
    acc += x;
  else if constexpr (W == -1.0f)
    acc -= x;
  else if constexpr (W != 0.0f)
    acc += x * W;
}

// One frequency's N samples of a pixel, or of a vector (V = HwyFloats), `sample(n)`, added to S, C
// and the sum (which start at zero), and the largest raised into `peak`.
template <int N, typename V, typename Sample>
GRIDSCAN_DECODE_INLINE void phaseSums(Sample&& sample, V& s, V& c, V& sum, V& peak) {
  [&]<int... n>(std::integer_sequence<int, n...>) GRIDSCAN_DECODE_LAMBDA {
    ((addScaled<kPhaseSin[N - 3][n]>(s, sample(n)), addScaled<kPhaseCos[N - 3][n]>(c, sample(n)),
      sum += sample(n), peak = ifLess(sample(n), peak, peak, sample(n))),
     ...);
  }
  (std::make_integer_sequence<int, N>{});
}

// A and B^2 of one frequency added to the pixel's sums (B^2: one square root at the end, over the
// frequencies, instead of one per frequency).
template <typename V>
GRIDSCAN_DECODE_INLINE void addModulation(V s, V c, V sum, float inv_n, V& background,
                                          V& modulation) {
  background += sum * inv_n;
  modulation += (4 * inv_n * inv_n) * (s * s + c * c);
}

// The phase from S and C, with A and B^2 added.
template <typename V>
GRIDSCAN_DECODE_INLINE void finishPixel(V s, V c, V sum, float inv_n, V& phase, V& background,
                                        V& modulation) {
  phase = atan2Approx(s, c);
  addModulation(s, c, sum, inv_n, background, modulation);
}

// 1 where a pixel (or each of a vector) with mean A `texture`, RMS B `confidence` and largest
// sample `peak` passes all three masks, else 0: the tests of FringeDecoder's last pass
// (fringe_decoder.cpp), which must stay the same. The values are finite (sums of samples), so a >=
// here is that pass's !(<).
template <typename V>
GRIDSCAN_DECODE_INLINE V unmaskedFlag(const MaskThresholds& t, V texture, V confidence, V peak) {
  const V zero{};
  return ifLessEqual(splat<V>(t.modulation), confidence,
                     ifLessEqual(splat<V>(t.dark), texture,
                                 ifLess(peak, splat<V>(t.saturation), splat<V>(1), zero), zero),
                     zero);
}
