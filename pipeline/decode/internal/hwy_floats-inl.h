// A Highway float vector with the operators and helpers that the per-pixel templates (the *.inc
// files beside this) use on float and on GCC's Floats, so that decode_kernel.cpp runs the very
// expressions of the row passes on every Highway target. Internal to pipeline/decode; included per
// target (Highway's -inl.h convention: the guard toggles with HWY_TARGET_TOGGLE).
#if defined(GRIDSCAN_DECODE_HWY_FLOATS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef GRIDSCAN_DECODE_HWY_FLOATS_INL_H_
#undef GRIDSCAN_DECODE_HWY_FLOATS_INL_H_
#else
#define GRIDSCAN_DECODE_HWY_FLOATS_INL_H_
#endif

#include <hwy/highway.h>

#include <cstddef>

HWY_BEFORE_NAMESPACE();
namespace gridscan::detail::HWY_NAMESPACE {

namespace hn = hwy::HWY_NAMESPACE;
using FloatTag = hn::ScalableTag<float>;

// One value per lane; value-initialised to zero, as V{} is for float and Floats. The constructors
// are written out: an implicit one would not be compiled for the target.
struct HwyFloats {
  HWY_INLINE HwyFloats() : v(hn::Zero(FloatTag())) {}
  HWY_INLINE HwyFloats(hn::Vec<FloatTag> x) : v(x) {}  // NOLINT: implicit, as {x} builds it
  hn::Vec<FloatTag> v;
};
struct HwyMask {
  hn::Mask<FloatTag> m;
};

HWY_INLINE HwyFloats splatFloats(float x) {
  return {hn::Set(FloatTag(), x)};
}

HWY_INLINE HwyFloats operator+(HwyFloats a, HwyFloats b) {
  return {hn::Add(a.v, b.v)};
}
HWY_INLINE HwyFloats operator-(HwyFloats a, HwyFloats b) {
  return {hn::Sub(a.v, b.v)};
}
HWY_INLINE HwyFloats operator*(HwyFloats a, HwyFloats b) {
  return {hn::Mul(a.v, b.v)};
}
HWY_INLINE HwyFloats operator/(HwyFloats a, HwyFloats b) {
  return {hn::Div(a.v, b.v)};
}
HWY_INLINE HwyFloats operator+(HwyFloats a, float b) {
  return a + splatFloats(b);
}
HWY_INLINE HwyFloats operator-(HwyFloats a, float b) {
  return a - splatFloats(b);
}
HWY_INLINE HwyFloats operator*(HwyFloats a, float b) {
  return a * splatFloats(b);
}
HWY_INLINE HwyFloats operator+(float a, HwyFloats b) {
  return splatFloats(a) + b;
}
HWY_INLINE HwyFloats operator-(float a, HwyFloats b) {
  return splatFloats(a) - b;
}
HWY_INLINE HwyFloats operator*(float a, HwyFloats b) {
  return splatFloats(a) * b;
}
HWY_INLINE HwyFloats operator/(float a, HwyFloats b) {
  return splatFloats(a) / b;
}
HWY_INLINE HwyFloats& operator+=(HwyFloats& a, HwyFloats b) {
  return a = a + b;
}
HWY_INLINE HwyFloats& operator-=(HwyFloats& a, HwyFloats b) {
  return a = a - b;
}

HWY_INLINE HwyMask operator<(HwyFloats a, HwyFloats b) {
  return {hn::Lt(a.v, b.v)};
}
HWY_INLINE HwyMask operator<=(HwyFloats a, HwyFloats b) {
  return {hn::Le(a.v, b.v)};
}
HWY_INLINE HwyMask operator>(HwyFloats a, HwyFloats b) {
  return {hn::Gt(a.v, b.v)};
}
HWY_INLINE HwyMask operator==(HwyFloats a, HwyFloats b) {
  return {hn::Eq(a.v, b.v)};
}
HWY_INLINE HwyMask operator>=(HwyFloats a, HwyFloats b) {
  return {hn::Ge(a.v, b.v)};
}
HWY_INLINE HwyMask operator&(HwyMask a, HwyMask b) {
  return {hn::And(a.m, b.m)};
}
HWY_INLINE HwyMask operator|(HwyMask a, HwyMask b) {
  return {hn::Or(a.m, b.m)};
}
HWY_INLINE HwyMask isNaN(HwyFloats x) {
  return {hn::IsNaN(x.v)};
}

// The helpers of simd.h, with its NaN handling: each is its a < b ? x : y as written.
HWY_INLINE HwyFloats select(HwyMask m, HwyFloats a, HwyFloats b) {
  return {hn::IfThenElse(m.m, a.v, b.v)};
}
HWY_INLINE HwyFloats ifLess(HwyFloats a, HwyFloats b, HwyFloats x, HwyFloats y) {
  return select(a < b, x, y);
}
HWY_INLINE HwyFloats ifLessEqual(HwyFloats a, HwyFloats b, HwyFloats x, HwyFloats y) {
  return select(a <= b, x, y);
}
HWY_INLINE HwyFloats larger(HwyFloats a, HwyFloats b) {
  return select(a < b, b, a);
}
HWY_INLINE HwyFloats smaller(HwyFloats a, HwyFloats b) {
  return select(a < b, a, b);
}
HWY_INLINE HwyFloats absValue(HwyFloats x) {
  return {hn::Abs(x.v)};
}
// r >= 0 with the sign bit of y.
HWY_INLINE HwyFloats withSignOf(HwyFloats r, HwyFloats y) {
  return {hn::CopySignToAbs(r.v, y.v)};
}
// Ties to even, NaN stays NaN: simd.h's roundNearest for |x| < 2^22, where it is defined.
HWY_INLINE HwyFloats roundNearest(HwyFloats x) {
  return {hn::Round(x.v)};
}
HWY_INLINE HwyFloats minusNearest(HwyFloats x) {
  return x - roundNearest(x);
}
HWY_INLINE HwyFloats sqrtValue(HwyFloats x) {
  return {hn::Sqrt(x.v)};
}
HWY_INLINE bool anySet(HwyMask m) {
  return !hn::AllFalse(FloatTag(), m.m);
}
HWY_INLINE std::size_t countSet(HwyMask m) {
  return hn::CountTrue(FloatTag(), m.m);
}
// The first n lanes.
HWY_INLINE HwyMask firstLanes(int n) {
  return {hn::FirstN(FloatTag(), std::size_t(n))};
}

}  // namespace gridscan::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // GRIDSCAN_DECODE_HWY_FLOATS_INL_H_ toggle
