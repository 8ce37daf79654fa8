#include "bench/decode/scalar_decoder.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan::bench {
namespace {

// x - round(x): a fraction of a cycle in [-0.5, 0.5].
float wrapCycles(float x) {
  return x - std::round(x);
}

}  // namespace

ScalarDecoder::ScalarDecoder(const RigModel& rig, const PatternSequence& sequence,
                             DecodeOptions options)
    : rig_(rig), sequence_(sequence), options_(options) {
  rig.validate("rig");
  const PatternSpec& spec = sequence.spec();
  if (spec.codec != PatternCodec::kHeterodyne || spec.periods.size() != 3 ||
      spec.orientation != FringeOrientation::kVertical || spec.steps > 64)
    throw Error(
        "scalar baseline: needs a heterodyne sequence of 3 periods, vertical fringes, at "
        "most 64 steps; got \"" +
        sequence.text() + "\"");
  for (int k = 0; k < sequence.count(); ++k) {
    const PatternInfo& info = sequence.info(k);
    frame_of_[info.frequency][info.step] = k;
  }
}

DepthPatch ScalarDecoder::decode(const FrameSet& frames) const {
  frames.validate("frame set");
  if (frames.bit_depth != 8) throw Error("scalar baseline: 8-bit frames only");
  const PatternSpec& spec = sequence_.spec();
  const int width = rig_.camera->width(), height = rig_.camera->height();
  const int steps = spec.steps;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float full = 255;
  const float saturation = options_.saturation * full, dark = options_.min_background * full,
              min_modulation = options_.min_modulation * full;

  float sin_delta[64], cos_delta[64];
  for (int n = 0; n < steps; ++n) {
    const double delta = 2 * std::numbers::pi * n / steps;
    sin_delta[n] = float(std::sin(delta));
    cos_delta[n] = float(std::cos(delta));
  }
  // Periods: level 0 the three fringes, level 1 their two beats, level 2 the one covering the
  // projector; the weights 1/P^2 normalised per level.
  const float p0[3] = {float(spec.periods[0]), float(spec.periods[1]), float(spec.periods[2])};
  const float p1[2] = {p0[0] * p0[1] / (p0[1] - p0[0]), p0[1] * p0[2] / (p0[2] - p0[1])};
  const float p2 = p1[0] * p1[1] / (p1[1] - p1[0]);
  float w0[3], w1[2];
  {
    const float t0 = 1 / (p0[0] * p0[0]) + 1 / (p0[1] * p0[1]) + 1 / (p0[2] * p0[2]);
    for (int i = 0; i < 3; ++i) w0[i] = 1 / (p0[i] * p0[i]) / t0;
    const float t1 = 1 / (p1[0] * p1[0]) + 1 / (p1[1] * p1[1]);
    for (int i = 0; i < 2; ++i) w1[i] = 1 / (p1[i] * p1[i]) / t1;
  }
  const float extent = float(spec.width);
  const float top_low = 0.5f * (extent - p2) - 0.5f;  // where the top level's period starts
  const float residual = options_.max_period_residual;

  const CameraIntrinsics& projector = rig_.projector.intrinsics;
  const float fx = float(projector.fx), cx = float(projector.cx);
  const Pose& pose = rig_.camera_to_projector;
  float r[9], t[3];
  for (int i = 0; i < 9; ++i) r[i] = float(pose.rotation(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) t[i] = float(pose.translation[i]);

  const Image8* image[3][64];
  for (int f = 0; f < 3; ++f)
    for (int n = 0; n < steps; ++n)
      image[f][n] = &std::get<Image8>(frames.frames[std::size_t(frame_of_[f][n])]);

  Grid<float> depth(width, height), confidence(width, height), texture(width, height);
  const Grid<float>& ray_x = rig_.camera->rayX();
  const Grid<float>& ray_y = rig_.camera->rayY();
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      float phase[3], a = 0, b = 0, peak = 0;
      for (int f = 0; f < 3; ++f) {
        float s = 0, c = 0, sum = 0;
        for (int n = 0; n < steps; ++n) {
          const float x = (*image[f][n])(u, v);
          s += x * sin_delta[n];
          c += x * cos_delta[n];
          sum += x;
          if (x > peak) peak = x;
        }
        phase[f] = std::atan2(s, c);
        a += sum / float(steps);
        b += 2.0f / float(steps) * std::sqrt(s * s + c * c);
      }
      a /= 3;
      b /= 3;
      texture(u, v) = a;
      confidence(u, v) = b;
      depth(u, v) = nan;
      if (peak >= saturation || a < dark || b < min_modulation) continue;

      // Heterodyne: fractions of a cycle, their beats, the top level's absolute coordinate.
      const float q0[3] = {phase[0] / (2 * std::numbers::pi_v<float>),
                           phase[1] / (2 * std::numbers::pi_v<float>),
                           phase[2] / (2 * std::numbers::pi_v<float>)};
      const float q1[2] = {wrapCycles(q0[0] - q0[1]), wrapCycles(q0[1] - q0[2])};
      const float q2 = wrapCycles(q1[0] - q1[1]);
      float x = p2 * q2;
      x -= p2 * std::floor((x - top_low) / p2);
      bool ok = true;
      float c1[2], mean1 = 0;
      for (int i = 0; i < 2; ++i) {
        c1[i] = p1[i] * (std::round(x / p1[i] - q1[i]) + q1[i]);
        mean1 += w1[i] * c1[i];
      }
      for (int i = 0; i < 2; ++i)
        if (std::fabs(c1[i] - mean1) > residual * p1[i]) ok = false;
      float c0[3], mean0 = 0;
      for (int i = 0; i < 3; ++i) {
        c0[i] = p0[i] * (std::round(mean1 / p0[i] - q0[i]) + q0[i]);
        mean0 += w0[i] * c0[i];
      }
      for (int i = 0; i < 3; ++i)
        if (std::fabs(c0[i] - mean0) > residual * p0[i]) ok = false;
      if (!ok || mean0 < -0.5f || mean0 > extent - 0.5f) continue;

      // The camera ray z (rx, ry, 1) in the projector frame is z w + t; its projector x_n is
      // (z w_x + t_x) / (z w_z + t_z) = s, the pinhole coordinate of the column.
      const float rx = ray_x(u, v), ry = ray_y(u, v);
      const float wx = r[0] * rx + r[1] * ry + r[2], wz = r[6] * rx + r[7] * ry + r[8];
      const float s = (mean0 - cx) / fx;
      const float z = (t[0] - t[2] * s) / (wz * s - wx);
      if (z > 0 && wz * z + t[2] > 0) depth(u, v) = z;
    }
  DepthPatch patch(rig_.camera, std::move(depth));
  patch.setConfidence(std::move(confidence));
  patch.setTexture(std::move(texture));
  patch.metadata() = frames.metadata;
  return patch;
}

}  // namespace gridscan::bench
