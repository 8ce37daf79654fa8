#include "pipeline/decode/fringe_decoder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/decode/internal/decode_kernel.h"
#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/simd.h"
#include "pipeline/decode/internal/temporal_unwrap.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kOrderResidualPx = 0.3f;  // nt: see TemporalUnwrap
constexpr int kRowsPerTake = 32;          // rows a decoding thread takes at a time

// The frames of one projector axis, by role.
struct AxisFrames {
  PatternAxis axis;
  float extent;
  std::vector<std::vector<int>> phase;  // [frequency][step] -> frame index
  std::vector<int> gray;                // Gray bits then the complementary bit
  detail::TemporalUnwrap unwrap;
};

void checkOptions(const DecodeOptions& o) {
  auto fraction = [](float value, const char* name) {
    if (!(value >= 0 && value <= 1))
      throw Error(std::string("decode options: ") + name + " = " + std::to_string(value) +
                  " is not a fraction of full scale in [0, 1]");
  };
  fraction(o.min_modulation, "min_modulation");
  fraction(o.min_background, "min_background");
  fraction(o.saturation, "saturation");
  if (!(o.saturation > 0)) throw Error("decode options: saturation must be above 0");
  if (!(o.max_period_residual > 0 && o.max_period_residual < 0.5f))
    throw Error("decode options: max_period_residual = " + std::to_string(o.max_period_residual) +
                " must lie in (0, 0.5): a residual of half a period cannot tell orders apart");
  if (o.threads < 0) throw Error("decode options: threads must be 0 (all) or more");
}

// Per band: the row buffers (a few KB each, so they stay in L1 while a row is decoded).
struct RowBuffers {
  RowBuffers(int width, int axes, int frequencies, int steps)
      : phase_shift(steps, width),
        phase(std::size_t(axes * frequencies), std::vector<float>(std::size_t(width))),
        coordinate(std::size_t(axes), std::vector<float>(std::size_t(width))),
        peak(std::size_t(width)),
        gray_background(std::size_t(width)),
        gray_modulation(std::size_t(width)),
        status(std::size_t(width)),
        live(std::size_t((width + detail::kChunk - 1) / detail::kChunk)) {}
  detail::PhaseShiftRow phase_shift;
  std::vector<std::vector<float>> phase;  // [axis * F + frequency]
  std::vector<std::vector<float>> coordinate;
  std::vector<float> peak;
  std::vector<float> gray_background, gray_modulation;  // this row's A and B for the Gray frames
  std::vector<float> gray_scratch;
  std::vector<DecodeStatus> status;  // when no DecodeMaps takes it
  std::vector<std::uint8_t> live;    // per chunk: has a pixel the masks leave (simd.h)
};

struct Thresholds {
  detail::MaskThresholds mask;
  float extent_u, extent_v;
  bool require_depth;
};

// The last pass, in place: A from its sum over the frequencies to the mean, B to the RMS of the
// frequencies' modulations (from the sum of their squares), the status, and NaN depth where it
// is not kValid. The saturated, dark and low-modulation tests must stay those of unmaskedFlag
// (phase_shift.h), by which liveChunks and the kernel (decode_kernel.h) skip the pixels they
// remove.
GRIDSCAN_DECODE_LOOP void finishRow(const Thresholds& t, int width, float group_scale,
                                    const float* __restrict peak, float* __restrict background,
                                    float* __restrict modulation, const float* __restrict cu,
                                    const float* __restrict cv, float* __restrict depth,
                                    DecodeStatus* __restrict status) {
  for (int u = 0; u < width; ++u) {
    const float a = background[u] * group_scale, b = std::sqrt(modulation[u] * group_scale);
    background[u] = a;
    modulation[u] = b;
    const bool in_range = cu[u] >= -0.5f && cu[u] <= t.extent_u - 0.5f && cv[u] >= -0.5f &&
                          cv[u] <= t.extent_v - 0.5f && (depth[u] > 0 || !t.require_depth);
    // Selects of integers, the highest priority last, so the loop has no control flow.
    std::int32_t code =
        in_range ? std::int32_t(DecodeStatus::kValid) : std::int32_t(DecodeStatus::kOutOfRange);
    code = cu[u] != cu[u] || cv[u] != cv[u] ? std::int32_t(DecodeStatus::kInconsistent) : code;
    code = b < t.mask.modulation ? std::int32_t(DecodeStatus::kLowModulation) : code;
    code = a < t.mask.dark ? std::int32_t(DecodeStatus::kDark) : code;
    code = peak[u] >= t.mask.saturation ? std::int32_t(DecodeStatus::kSaturated) : code;
    status[u] = DecodeStatus(code);
    depth[u] = code == 0 ? depth[u] : kNaN;
  }
}

}  // namespace

struct FringeDecoder::State {
  State(const RigModel& r, const PatternSequence& s, const DecodeOptions& o)
      : rig(r), sequence(s), options(o), triangulation(r) {}
  RigModel rig;
  PatternSequence sequence;
  DecodeOptions options;
  detail::ProjectorTriangulation triangulation;
  std::vector<AxisFrames> axes;  // kU first
  bool fast = false;             // the sequence suits decode_kernel.h
  int target = detail::kBestTarget;

  // `counts` (this thread's) gets the pixels per status, when given.
  template <typename T>
  void decodeRows(const std::vector<const Grid<T>*>& frames, int v0, int v1,
                  const Thresholds& thresholds, DepthPatch& patch, DecodeCounts* counts,
                  DecodeMaps* maps) const;
  template <typename T>
  void decodeRowsFast(const std::vector<const Grid<T>*>& frames, int v0, int v1,
                      const Thresholds& thresholds, DepthPatch& patch, DecodeCounts* counts) const;
  void decode(const FrameSet& frames, DepthPatch& patch, DecodeCounts* counts,
              DecodeMaps* maps) const;
};

FringeDecoder::FringeDecoder(const RigModel& rig, const PatternSequence& sequence,
                             DecodeOptions options) {
  rig.validate("rig");
  checkOptions(options);
  const CameraIntrinsics& p = rig.projector.intrinsics;
  if (sequence.spec().width != p.width || sequence.spec().height != p.height)
    throw Error("pattern sequence \"" + sequence.text() + "\" is for a " +
                std::to_string(sequence.spec().width) + "x" +
                std::to_string(sequence.spec().height) + " projector, the rig's is " +
                std::to_string(p.width) + "x" + std::to_string(p.height));
  if (sequence.spec().orientation == FringeOrientation::kHorizontal)
    throw Error("pattern sequence \"" + sequence.text() +
                "\": horizontal fringes alone are not decoded; use orient=v or orient=vh");
  state_ = std::make_unique<State>(rig, sequence, options);
  const int steps = sequence.spec().steps;
  for (PatternAxis axis : sequence.axes()) {
    AxisFrames a{
        axis,
        float(sequence.extent(axis)),
        std::vector<std::vector<int>>(sequence.spec().periods.size(),
                                      std::vector<int>(std::size_t(steps))),
        {},
        detail::TemporalUnwrap(sequence, axis, options.max_period_residual, kOrderResidualPx)};
    for (int k = 0; k < sequence.count(); ++k) {
      const PatternInfo& info = sequence.info(k);
      if (info.axis != axis) continue;
      if (info.kind == PatternKind::kPhase)
        a.phase[std::size_t(info.frequency)][std::size_t(info.step)] = k;
      else if (info.kind == PatternKind::kGray)
        a.gray.push_back(k);
    }
    state_->axes.push_back(std::move(a));
  }
  // The kernel always tests the depth.
  state_->fast = options.require_depth &&
                 std::all_of(state_->axes.begin(), state_->axes.end(), [&](const AxisFrames& a) {
                   return detail::kernelSupports(a.unwrap, steps);
                 });
  state_->target = detail::resolveKernelTarget(options.target, "decode options: target");
}

FringeDecoder::~FringeDecoder() = default;
FringeDecoder::FringeDecoder(FringeDecoder&&) noexcept = default;
FringeDecoder& FringeDecoder::operator=(FringeDecoder&&) noexcept = default;

const RigModel& FringeDecoder::rig() const {
  return state_->rig;
}
const PatternSequence& FringeDecoder::sequence() const {
  return state_->sequence;
}
const DecodeOptions& FringeDecoder::options() const {
  return state_->options;
}
std::string FringeDecoder::target() const {
  return detail::kernelTargetName(state_->target);
}

std::vector<std::string> decodeTargets() {
  return detail::compiledKernelTargets();
}
std::vector<std::string> runnableDecodeTargets() {
  return detail::runnableKernelTargets();
}

template <typename T>
void FringeDecoder::State::decodeRowsFast(const std::vector<const Grid<T>*>& frames, int v0, int v1,
                                          const Thresholds& thresholds, DepthPatch& patch,
                                          DecodeCounts* counts) const {
  const int width = patch.width();
  const bool both = axes.size() > 1;
  const AxisFrames& second = axes.back();
  const detail::KernelPlan f{int(axes.size()),
                             {&axes[0].unwrap, &second.unwrap},
                             {thresholds.extent_u, thresholds.extent_v},
                             {int(axes[0].gray.size()), both ? int(second.gray.size()) : 0},
                             &triangulation.constants(),
                             both ? triangulation.pixelSteps() : triangulation.columnSteps(),
                             thresholds.mask,
                             sequence.spec().steps,
                             axes[0].unwrap.frequencies()};
  const CameraModel& camera = *rig.camera;
  std::vector<const T*> samples;  // phase by axis, frequency and step, then Gray by axis
  for (int v = v0; v < v1; ++v) {
    samples.clear();
    for (const AxisFrames& axis : axes)
      for (const std::vector<int>& steps : axis.phase)
        for (int k : steps) samples.push_back(frames[std::size_t(k)]->row(v));
    for (const AxisFrames& axis : axes)
      for (int k : axis.gray) samples.push_back(frames[std::size_t(k)]->row(v));
    detail::kernelRow(target, f, samples.data(), camera.rayX().row(v), camera.rayY().row(v), width,
                      patch.depth().row(v), patch.texture()->row(v), patch.confidence()->row(v),
                      counts ? counts->pixels.data() : nullptr);
  }
}

template <typename T>
void FringeDecoder::State::decodeRows(const std::vector<const Grid<T>*>& frames, int v0, int v1,
                                      const Thresholds& thresholds, DepthPatch& patch,
                                      DecodeCounts* counts, DecodeMaps* maps) const {
  if (fast && !maps) return decodeRowsFast(frames, v0, v1, thresholds, patch, counts);
  const int width = patch.width();
  const std::size_t frequencies = sequence.spec().periods.size();
  const int steps = sequence.spec().steps;
  const float group_scale = 1.0f / float(frequencies * axes.size());
  RowBuffers b(width, int(axes.size()), int(frequencies), steps);
  std::vector<const T*> rows;
  std::vector<const float*> phase_rows(frequencies);
  // Without horizontal fringes v_p is unknown: a row of zeros passes the range test.
  const std::vector<float> no_coordinate(std::size_t(width), 0.0f);
  for (int v = v0; v < v1; ++v) {
    // A and B^2 are summed over the frequencies straight into the patch's texture and confidence.
    float* background = patch.texture()->row(v);
    float* modulation = patch.confidence()->row(v);
    float* depth = patch.depth().row(v);
    std::fill(background, background + width, 0.0f);
    std::fill(modulation, modulation + width, 0.0f);
    std::fill(b.peak.begin(), b.peak.end(), 0.0f);
    for (std::size_t a = 0; a < axes.size(); ++a)
      for (std::size_t f = 0; f < frequencies; ++f) {
        rows.clear();
        for (int k : axes[a].phase[f]) rows.push_back(frames[std::size_t(k)]->row(v));
        b.phase_shift.run(rows.data(), b.phase[a * frequencies + f].data(), background, modulation,
                          b.peak.data());
      }
    // Gray frames can still saturate a pixel of a live chunk; the last pass masks it then.
    detail::liveChunks(thresholds.mask, group_scale, background, modulation, b.peak.data(), width,
                       b.live.data());
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const AxisFrames& axis = axes[a];
      float* coordinate = b.coordinate[a].data();
      if (axis.gray.empty()) {
        for (std::size_t f = 0; f < frequencies; ++f)
          phase_rows[f] = b.phase[a * frequencies + f].data();
        axis.unwrap.unwrapRow(phase_rows.data(), width, b.live.data(), coordinate);
        continue;
      }
      // The Gray frames are thresholded against this row's mean A and modulation B.
      rows.clear();
      for (int k : axis.gray) {
        rows.push_back(frames[std::size_t(k)]->row(v));
        detail::trackPeak(rows.back(), width, b.peak.data());
      }
      for (std::size_t u = 0; u < std::size_t(width); ++u) {
        b.gray_background[u] = background[u] * group_scale;
        b.gray_modulation[u] = std::sqrt(modulation[u] * group_scale);
      }
      axis.unwrap.unwrapGrayRow(b.phase[a * frequencies].data(), rows.data(),
                                b.gray_background.data(), b.gray_modulation.data(), width,
                                b.gray_scratch, coordinate);
    }
    const float* cu = b.coordinate[0].data();
    const float* cv = axes.size() > 1 ? b.coordinate[1].data() : no_coordinate.data();
    if (axes.size() > 1)
      triangulation.pixelRow(v, cu, cv, b.live.data(), depth);
    else
      triangulation.columnRow(v, cu, b.live.data(), depth);
    DecodeStatus* status = maps ? maps->status.row(v) : b.status.data();
    finishRow(thresholds, width, group_scale, b.peak.data(), background, modulation, cu, cv, depth,
              status);
    if (counts)
      for (int u = 0; u < width; ++u) ++counts->pixels[std::size_t(status[u])];
    if (!maps) continue;
    for (std::size_t i = 0; i < b.phase.size(); ++i)
      std::copy(b.phase[i].begin(), b.phase[i].end(), maps->wrapped_phase[i].row(v));
    for (int u = 0; u < width; ++u) {
      const bool decoded = status[u] == DecodeStatus::kValid;
      maps->projector_u(u, v) = decoded ? cu[u] : kNaN;
      if (axes.size() > 1) maps->projector_v(u, v) = decoded ? cv[u] : kNaN;
    }
  }
}

DepthPatch FringeDecoder::decode(const FrameSet& frames, DecodeMaps* maps) const {
  // decode() writes every depth value, so the grid starts uninitialised rather than NaN-filled.
  const CameraModel& camera = *state_->rig.camera;
  DepthPatch patch(state_->rig.camera, Grid<float>(camera.width(), camera.height()));
  decode(frames, patch, maps);
  return patch;
}

void FringeDecoder::decode(const FrameSet& frames, DepthPatch& patch, DecodeMaps* maps) const {
  state_->decode(frames, patch, nullptr, maps);
}

DepthPatch FringeDecoder::decode(const FrameSet& frames, DecodeCounts& counts,
                                 DecodeMaps* maps) const {
  const CameraModel& camera = *state_->rig.camera;
  DepthPatch patch(state_->rig.camera, Grid<float>(camera.width(), camera.height()));
  decode(frames, patch, counts, maps);
  return patch;
}

void FringeDecoder::decode(const FrameSet& frames, DepthPatch& patch, DecodeCounts& counts,
                           DecodeMaps* maps) const {
  state_->decode(frames, patch, &counts, maps);
}

void FringeDecoder::State::decode(const FrameSet& frames, DepthPatch& patch, DecodeCounts* counts,
                                  DecodeMaps* maps) const {
  const State& s = *this;
  frames.validate("frame set");
  if (!(frames.sequence == s.sequence))
    throw Error("frame set: its pattern sequence \"" + frames.sequence.text() +
                "\" is not the decoder's \"" + s.sequence.text() + "\"");
  const int w = s.rig.camera->width(), h = s.rig.camera->height();
  if (frames.width() != w || frames.height() != h)
    throw Error("frame set: frames are " + std::to_string(frames.width()) + "x" +
                std::to_string(frames.height()) + ", the camera's are " + std::to_string(w) + "x" +
                std::to_string(h));
  if (!(patch.camera().intrinsics() == s.rig.camera->intrinsics()))
    throw Error("decode: the output patch is of another camera than the rig's");

  // Every value of the grids is written below, so grids of the right size are reused as they are.
  if (!patch.hasConfidence()) patch.setConfidence(Grid<float>(w, h));
  if (!patch.hasTexture()) patch.setTexture(Grid<float>(w, h));
  patch.setPose(Pose::identity());
  patch.metadata() = frames.metadata;
  patch.metadata().pattern = s.sequence.text();
  if (maps) {
    const std::size_t phases = s.axes.size() * s.sequence.spec().periods.size();
    maps->wrapped_phase.resize(phases);
    for (Grid<float>& g : maps->wrapped_phase)
      if (g.width() != w || g.height() != h) g = Grid<float>(w, h);
    if (maps->projector_u.width() != w || maps->projector_u.height() != h)
      maps->projector_u = Grid<float>(w, h);
    if (s.axes.size() < 2)
      maps->projector_v = Grid<float>();
    else if (maps->projector_v.width() != w || maps->projector_v.height() != h)
      maps->projector_v = Grid<float>(w, h);
    if (maps->status.width() != w || maps->status.height() != h)
      maps->status = Grid<DecodeStatus>(w, h);
  }

  const float full = float((1 << frames.bit_depth) - 1);
  Thresholds t;
  t.mask.saturation = s.options.saturation * full;
  t.mask.dark = s.options.min_background * full;
  t.mask.modulation = s.options.min_modulation * full;
  t.extent_u = s.axes[0].extent;
  t.extent_v = s.axes.size() > 1 ? s.axes[1].extent : 1.0f;
  t.require_depth = s.options.require_depth;

  auto run = [&](const auto& first) {
    using Image = std::decay_t<decltype(first)>;
    std::vector<const Image*> views;
    for (const FrameImage& f : frames.frames) views.push_back(&std::get<Image>(f));
    // Rows cost what their unmasked pixels cost, so threads take chunks of rows as they finish.
    // Each thread counts on its own and adds its counts once.
    std::mutex adding;
    detail::forRowChunks(h, s.options.threads, kRowsPerTake, [&](const auto& take) {
      DecodeCounts mine;
      for (int v0, v1; take(v0, v1);)
        s.decodeRows(views, v0, v1, t, patch, counts ? &mine : nullptr, maps);
      if (!counts) return;
      const std::lock_guard lock(adding);
      for (std::size_t i = 0; i < mine.pixels.size(); ++i) counts->pixels[i] += mine.pixels[i];
    });
  };
  if (counts) *counts = DecodeCounts{};
  std::visit(run, frames.frames.front());
}

}  // namespace gridscan
