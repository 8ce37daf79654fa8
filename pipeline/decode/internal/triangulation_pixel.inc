// Column and pixel triangulation of one pixel (or of a vector of pixels): for V = float where
// projector_triangulation.h includes this into namespace gridscan::detail (the row passes), and for
// V = HwyFloats where decode_kernel.cpp includes it into each Highway target's namespace. A
// template defined outside a target's namespace is not compiled for that target, and GCC inlines
// none of its code into one; hence no include guard.

template <typename V>
struct ProjectorRay {
  V wx, wy, wz;  // the camera ray (x, y, 1) rotated into the projector frame
};

template <typename V>
GRIDSCAN_DECODE_INLINE ProjectorRay<V> rotate(const ProjectorTriangulation::Constants& k, V x,
                                              V y) {
  return {k.r[0] * x + k.r[1] * y + k.r[2], k.r[3] * x + k.r[4] * y + k.r[5],
          k.r[6] * x + k.r[7] * y + k.r[8]};
}

// radial(k, r2) - 1, which the column solve uses without the 1 (IEEE arithmetic keeps
// (1 + x) - 1 as written).
template <typename V>
GRIDSCAN_DECODE_INLINE V radialExcess(const ProjectorTriangulation::Constants& k, V r2) {
  return r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
}

template <typename V>
GRIDSCAN_DECODE_INLINE V radial(const ProjectorTriangulation::Constants& k, V r2) {
  return 1 + radialExcess(k, r2);
}

// Depth of the point on the camera ray whose projector x_n is s, or NaN when it is not in front of
// both devices.
template <typename V>
GRIDSCAN_DECODE_INLINE V depthAt(const ProjectorTriangulation::Constants& k,
                                 const ProjectorRay<V>& w, V s) {
  const V z = (k.t[0] - k.t[2] * s) / (w.wz * s - w.wx);
  const V zero{}, nan = splat<V>(std::numeric_limits<float>::quiet_NaN());
  return select((z > zero) & (w.wz * z + k.t[2] > zero), z, nan);
}

// The epipolar line y_n = m x_n + c of a camera ray (w = R r) in the projector's normalised plane.
template <typename V>
GRIDSCAN_DECODE_INLINE void epipolarLine(const ProjectorTriangulation::Constants& k,
                                         const ProjectorRay<V>& w, V& m, V& c) {
  // The line joins the homogeneous points t (the epipole) and w (the vanishing point): t x w, and
  // one division normalises it.
  const V l0 = k.t[1] * w.wz - k.t[2] * w.wy;
  const V l1 = k.t[2] * w.wx - k.t[0] * w.wz;
  const V l2 = k.t[0] * w.wy - k.t[1] * w.wx;
  const V inv = -1 / l1;
  m = l0 * inv;
  c = l2 * inv;
}

// The depth of camera ray (rx, ry) from the distorted projector column up, by `steps` Newton steps
// (an std::integral_constant in the row loops, where a constant count vectorises, or an int); NaN
// where the point is not in front of both devices. The approximations below leave errors that the
// next step squares; the constructor's step count covers them.
template <typename V, typename Steps>
GRIDSCAN_DECODE_INLINE V columnPixel(const ProjectorTriangulation::Constants& k, V rx, V ry, V up,
                                     Steps steps) {
  const float inv_fx = 1 / k.fx;
  const ProjectorRay<V> w = rotate(k, rx, ry);
  V m, c;
  epipolarLine(k, w, m, c);
  const V ud = (up - k.cx) * inv_fx;
  const V y0 = m * ud + c;
  // The radial inverse to first order, ud (1 - e) for ud / (1 + e), with r taken at (ud, y0).
  V s = ud - ud * radialExcess(k, ud * ud + y0 * y0);
  for (int i = 0; i < steps; ++i) {
    const V yn = m * s + c;
    const V s2 = s * s;
    const V r2 = s2 + yn * yn;
    const V e = radialExcess(k, r2);
    const V drad = k.k1 + r2 * (2 * k.k2 + 3 * k.k3 * r2);
    const V f = s + s * e + 2 * k.p1 * s * yn + k.p2 * (r2 + 2 * s2) - ud;
    // The slope 1 + delta without the tangential terms, and f / (1 + delta) as f (1 - delta).
    const V delta = e + 2 * s * drad * (s + m * yn);
    s -= f - f * delta;
  }
  return depthAt(k, w, s);
}

// Undistorts the projector's normalised (x, y) in place by `steps` Newton steps from the radial
// inverse.
template <typename V, typename Steps>
GRIDSCAN_DECODE_INLINE void undistort(const ProjectorTriangulation::Constants& k, V& x, V& y,
                                      Steps steps) {
  const V xd = x, yd = y;
  const V scale = 1 / radial(k, xd * xd + yd * yd);
  x = xd * scale;
  y = yd * scale;
  for (int i = 0; i < steps; ++i) {
    const V r2 = x * x + y * y, xy = x * y;
    const V rad = radial(k, r2);
    const V drad = k.k1 + r2 * (2 * k.k2 + 3 * k.k3 * r2);
    const V ex = x * rad + 2 * k.p1 * xy + k.p2 * (r2 + 2 * x * x) - xd;
    const V ey = y * rad + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * xy - yd;
    const V j00 = rad + 2 * x * x * drad + 2 * k.p1 * y + 6 * k.p2 * x;
    const V j01 = 2 * xy * drad + 2 * k.p1 * x + 2 * k.p2 * y;
    const V j11 = rad + 2 * y * y * drad + 6 * k.p1 * y + 2 * k.p2 * x;
    const V inv = 1 / (j00 * j11 - j01 * j01);
    x -= (j11 * ex - j01 * ey) * inv;
    y -= (j00 * ey - j01 * ex) * inv;
  }
}

// The depth of camera ray (rx, ry) from both distorted projector coordinates (up, vp), by `steps`
// Newton steps of the 2D undistortion (as columnPixel's); NaN where the point is not in front of
// both devices. The depth is that of the epipolar line's point nearest to the undistorted point.
template <typename V, typename Steps>
GRIDSCAN_DECODE_INLINE V projectorPixel(const ProjectorTriangulation::Constants& k, V rx, V ry,
                                        V up, V vp, Steps steps) {
  const float inv_fx = 1 / k.fx, inv_fy = 1 / k.fy;
  const ProjectorRay<V> w = rotate(k, rx, ry);
  V m, c;
  epipolarLine(k, w, m, c);
  V x = (up - k.cx) * inv_fx, y = (vp - k.cy) * inv_fy;
  undistort(k, x, y, steps);
  // The foot of (x, y) on the epipolar line y = m s + c.
  return depthAt(k, w, (x + m * (y - c)) / (1 + m * m));
}
