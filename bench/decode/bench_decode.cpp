// Bench suite `decode` (issues 4 and 13): FringeDecoder on 3 frequencies x 4 steps of 1280x1024
// 8-bit frames of the simulator's sphere-on-plane, on one core and on all, against the memory floor
// (reading the same 12 frames once, same run), a plain scalar decoder of the same frames built
// into the benchmark, and OpenCV contrib's structured_light (SinusoidalPattern PSP and its
// unwrapping) on frames of the same size, timed side by side in the same run; the same for each
// SIMD target of the Highway kernel that this CPU runs, forced; 12-bit frames, the other codecs and
// both orientations against the same floor, by the dispatch's target and by avx2 forced. Also: the
// decoded acquisition ratio and depth error against the simulator's truth, which target the
// dispatch picked, and the time of each stage of the row passes (their own row functions, called
// the way the decoder calls them).
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "bench/decode/scalar_decoder.h"
#include "bench/report.h"
#include "bench/timing.h"
#include "pipeline/decode/fringe_decoder.h"
#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/simd.h"
#include "pipeline/decode/internal/temporal_unwrap.h"
#include "sim/frame_set_render.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

#ifdef GRIDSCAN_BENCH_PEERS
#include "bench/decode/peer_opencv_structured_light.h"
#endif

namespace gridscan::bench {
namespace {

constexpr int kRounds = 41;       // ours and the floors: a few ms each, interleaved
constexpr int kBaselineReps = 7;  // the scalar baseline: ~100 ms each
constexpr int kPeerReps = 5;      // OpenCV: ~1 s each
constexpr double kPi = 3.14159265358979323846;

// Issue 13's time goal for a patch on one core, by target (0: none).
double goalMs(const std::string& target) {
  return target == "avx3" ? 4 : target == "avx2" ? 6 : 0;
}

std::string targetGoal(const std::string& target, double ms) {
  const double limit = goalMs(target);
  return limit > 0 ? format("goal for %s: at most %.0f ms on one core: %s", target.c_str(), limit,
                            goal(ms <= limit).c_str())
                   : format("no time goal for %s", target.c_str());
}

// ---- The memory floor ----

using Bytes = std::span<const std::byte>;

std::atomic<std::uint64_t> sink{0};

// Reads every byte of `inputs` once: a 64-bit word sum, which GCC vectorises and cannot drop (it
// goes to an atomic). When `out` is not empty, also writes it once.
void readOnce(const std::vector<Bytes>& inputs, std::span<std::byte> out) {
  std::uint64_t sum = 0;
  for (const Bytes in : inputs) {
    const auto* p = reinterpret_cast<const std::uint64_t*>(in.data());
    for (std::size_t i = 0, n = in.size() / 8; i < n; ++i) sum += p[i];
  }
  if (!out.empty()) std::memset(out.data(), int(sum & 0x7f), out.size());
  sink += sum;
}

long minorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// ---- Which SIMD code runs ----

struct SimdPath {
  int level = 1;  // x86-64 micro-architecture level of the row passes' clone: 1 default, 3 or 4
  std::string text;
};

SimdPath simdPath(const FringeDecoder& decoder) {
  std::string built, runs;
  for (const std::string& t : decodeTargets()) built += (built.empty() ? "" : ", ") + t;
  for (const std::string& t : runnableDecodeTargets()) runs += (runs.empty() ? "" : ", ") + t;
  SimdPath p;
  p.text = format(
      "SIMD: the decode without DecodeMaps runs the Highway kernel "
      "(pipeline/decode/internal/decode_kernel.cpp, HWY_DYNAMIC_DISPATCH over the targets built: "
      "%s; this CPU runs %s; the dispatch picked %s); the row passes (with DecodeMaps) are GCC "
      "auto-vectorised loops built as target_clones",
      built.c_str(), runs.c_str(), decoder.target().c_str());
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  __builtin_cpu_init();
  const bool v3 = __builtin_cpu_supports("x86-64-v3"), v4 = __builtin_cpu_supports("x86-64-v4");
  p.level = v4 ? 4 : v3 ? 3 : 1;
  p.text += format(" default / arch=x86-64-v3 / arch=x86-64-v4, of which this CPU runs %s",
                   v4   ? "arch=x86-64-v4 (AVX-512)"
                   : v3 ? "arch=x86-64-v3 (AVX2 + FMA)"
                        : "default (x86-64 baseline, SSE2)");
#endif
  return p;
}

// ---- The decoder's stages, one at a time ----

// The decoder's per-row passes for a heterodyne sequence of vertical fringes (the row functions of
// pipeline/decode, called as FringeDecoder::decode calls them, 1 thread), each timed over every
// row: the phase pass (PhaseShiftRow::run for each frequency: the N-step sums, atan2, A, B^2 and
// the peak), temporal unwrapping and triangulation. What they leave out is the last pass (masks,
// status, depth, confidence and texture rows) and the set-up, which the caller gets as the rest of
// the time.
class StageSplit {
 public:
  StageSplit(const RigModel& model, const PatternSequence& sequence, const FrameSet& frames)
      : width_(frames.width()),
        height_(frames.height()),
        steps_(sequence.spec().steps),
        frequencies_(int(sequence.spec().periods.size())),
        unwrap_(sequence, PatternAxis::kU, DecodeOptions{}.max_period_residual, 0.3f),
        triangulation_(model),
        phase_shift_(steps_, width_) {
    const std::size_t nf = std::size_t(frequencies_), ns = std::size_t(steps_);
    const std::size_t nw = std::size_t(width_);
    frame_.assign(nf, std::vector<const Image8*>(ns));
    for (int k = 0; k < sequence.count(); ++k) {
      const PatternInfo& info = sequence.info(k);
      frame_[std::size_t(info.frequency)][std::size_t(info.step)] =
          &std::get<Image8>(frames.frames[std::size_t(k)]);
    }
    phase_.assign(nf, std::vector<float>(nw));
    for (const auto& p : phase_) phase_rows_.push_back(p.data());
    rows_.resize(ns);
    for (auto* row : {&background_, &modulation_, &peak_, &coordinate_, &depth_}) row->resize(nw);
    live_.resize((nw + detail::kChunk - 1) / detail::kChunk);
    const DecodeOptions options;
    mask_ = {options.saturation * 255, options.min_background * 255, options.min_modulation * 255};
  }

  // One pass over every row; the three stage times of it are kept.
  void run() {
    std::chrono::steady_clock::duration d_phase{}, d_unwrap{}, d_triangulate{};
    for (int v = 0; v < height_; ++v) {
      const auto t0 = std::chrono::steady_clock::now();
      std::fill(background_.begin(), background_.end(), 0.0f);
      std::fill(modulation_.begin(), modulation_.end(), 0.0f);
      std::fill(peak_.begin(), peak_.end(), 0.0f);
      for (std::size_t f = 0; f < frame_.size(); ++f) {
        for (std::size_t n = 0; n < rows_.size(); ++n) rows_[n] = frame_[f][n]->row(v);
        phase_shift_.run(rows_.data(), phase_[f].data(), background_.data(), modulation_.data(),
                         peak_.data());
      }
      const auto t1 = std::chrono::steady_clock::now();
      detail::liveChunks(mask_, 1.0f / float(frequencies_), background_.data(), modulation_.data(),
                         peak_.data(), width_, live_.data());
      unwrap_.unwrapRow(phase_rows_.data(), width_, live_.data(), coordinate_.data());
      const auto t2 = std::chrono::steady_clock::now();
      triangulation_.columnRow(v, coordinate_.data(), live_.data(), depth_.data());
      const auto t3 = std::chrono::steady_clock::now();
      d_phase += t1 - t0;
      d_unwrap += t2 - t1;
      d_triangulate += t3 - t2;
    }
    sink += std::uint64_t(depth_[std::size_t(width_ / 2)] > 0);
    using Ms = std::chrono::duration<double, std::milli>;
    phase_ms_.push_back(Ms(d_phase).count());
    unwrap_ms_.push_back(Ms(d_unwrap).count());
    triangulate_ms_.push_back(Ms(d_triangulate).count());
  }

  // Medians over the runs after the first (the warm-up).
  double phaseMs() const { return median({phase_ms_.begin() + 1, phase_ms_.end()}); }
  double unwrapMs() const { return median({unwrap_ms_.begin() + 1, unwrap_ms_.end()}); }
  double triangulateMs() const {
    return median({triangulate_ms_.begin() + 1, triangulate_ms_.end()});
  }
  int newtonSteps() const { return triangulation_.columnSteps(); }

 private:
  int width_, height_, steps_, frequencies_;
  detail::TemporalUnwrap unwrap_;
  detail::ProjectorTriangulation triangulation_;
  detail::PhaseShiftRow phase_shift_;
  std::vector<std::vector<const Image8*>> frame_;  // [frequency][step]
  std::vector<std::vector<float>> phase_;
  std::vector<const float*> phase_rows_;
  std::vector<const std::uint8_t*> rows_;
  std::vector<float> background_, modulation_, peak_, coordinate_, depth_;
  std::vector<std::uint8_t> live_;
  detail::MaskThresholds mask_{};
  std::vector<double> phase_ms_, unwrap_ms_, triangulate_ms_;
};

// ---- Accuracy against the simulator's truth ----

struct DepthError {
  std::size_t compared = 0, over_1mm = 0;
  double median = 0;  // mm
};

DepthError depthError(const DepthPatch& patch, const DepthPatch& truth) {
  std::vector<double> errors;
  DepthError e;
  for (std::size_t i = 0; i < patch.depth().size(); ++i) {
    const float d = patch.depth()[i], t = truth.depth()[i];
    if (std::isnan(d) || std::isnan(t)) continue;
    errors.push_back(std::abs(double(d) - double(t)));
    e.over_1mm += errors.back() > 1.0;
  }
  e.compared = errors.size();
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(errors.size() / 2),
                     errors.end());
    e.median = errors[errors.size() / 2];
  }
  return e;
}

}  // namespace

int run(const char* out_path) {
  Report report("decode");

  // ---- Input: the sphere-on-plane seen by the default rig, het 20,22,24 x 4 steps ----
  const sim::RigSpec rig;  // default rig: 1280x1024 8-bit camera, 912x1140 projector
  PatternSpec spec;
  spec.codec = PatternCodec::kHeterodyne;
  spec.steps = 4;
  spec.periods = {20, 22, 24};
  spec.gamma = rig.projector.gamma;  // drive levels pre-compensate the projector's gamma
  const PatternSequence sequence(spec);
  const RigModel model = rig.model();
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const FrameSet frames = sim::renderFrameSet(view, sequence, 1);
  const int width = frames.width(), height = frames.height();
  std::vector<Bytes> frame_bytes;
  for (const FrameImage& f : frames.frames) {
    const Image8& image = std::get<Image8>(f);
    frame_bytes.push_back(std::as_bytes(std::span(image.data(), image.size())));
  }
  const double frame_mb = double(frame_bytes.size() * frame_bytes[0].size()) / 1e6;
  const std::string input = format(
      "input: sphere-on-plane view 0, %dx%d 8-bit, default sim::RigSpec, sequence \"%s\" (%d "
      "frames, "
      "%.1f MB), gamma pre-compensated",
      width, height, sequence.text().c_str(), sequence.count(), frame_mb);
  std::printf("%s\n", input.c_str());

  const double speedup = twoThreadSpeedup();
  report.add({"machine_two_thread_speedup", speedup, "x", "", std::nullopt,
              "two threads spinning vs one, measured at the start of this run: the most the "
              "all-threads row can gain over 1 thread here"});

  // ---- Ours, 1 thread and all threads, against the memory floor, interleaved ----
  const FringeDecoder decoder1(model, sequence, {.threads = 1});
  const FringeDecoder decoder_all(model, sequence, {.threads = 0});
  const SimdPath simd = simdPath(decoder1);
  std::printf("%s\n", simd.text.c_str());
  // One decoder per target this CPU runs, forced, timed in the same rounds.
  const std::vector<std::string> targets = runnableDecodeTargets();
  std::vector<FringeDecoder> by_target;
  std::vector<DepthPatch> by_target_patch;
  for (const std::string& t : targets) {
    by_target.emplace_back(model, sequence, DecodeOptions{.threads = 1, .target = t});
    by_target_patch.emplace_back(model.camera);
  }
  const int all_threads = int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::byte> scratch(3 * std::size_t(width) * std::size_t(height) * sizeof(float));
  // The decoder writes into a patch it is given (reusing its grids, as a stream of frame sets
  // does) or returns a new one (fresh memory: page faults).
  DepthPatch reused1(model.camera), reused_all(model.camera), with_maps(model.camera);
  DecodeMaps maps;
  StageSplit stages(model, sequence, frames);
  std::vector<std::function<void()>> runs = {
      [&] { readOnce(frame_bytes, {}); },
      [&] { readOnce(frame_bytes, scratch); },
      [&] { decoder1.decode(frames, reused1); },
      [&] { decoder_all.decode(frames, reused_all); },
      [&] { sink += std::uint64_t(decoder1.decode(frames).width()); },
      [&] { sink += std::uint64_t(decoder_all.decode(frames).width()); },
      [&] { stages.run(); },
      [&] { decoder1.decode(frames, with_maps, &maps); }};
  constexpr std::size_t kFirstTarget = 8;  // runs[kFirstTarget + i]: targets[i]
  for (std::size_t i = 0; i < targets.size(); ++i)
    runs.push_back([&, i] { by_target[i].decode(frames, by_target_patch[i]); });
  const std::vector<Timing> ms = interleaved(kRounds, runs);
  const double floor_ms = ms[0].wall_ms, floor_rw_ms = ms[1].wall_ms, ours1_ms = ms[2].wall_ms,
               ours_all_ms = ms[3].wall_ms, fresh1_ms = ms[4].wall_ms, fresh_all_ms = ms[5].wall_ms;
  // Page faults of one decode once warm, into the reused patch and into a new one.
  auto faultsPerDecode = [&](auto&& decode) {
    const long before = minorFaults();
    for (int i = 0; i < 10; ++i) decode();
    return double(minorFaults() - before) / 10;
  };
  const double faults_reused = faultsPerDecode([&] { decoder1.decode(frames, reused1); });
  const double faults_fresh =
      faultsPerDecode([&] { sink += std::uint64_t(decoder1.decode(frames).width()); });
  std::printf(
      "decode: %.2f ms (1 thread), %.2f ms (%d threads) into a reused patch; %.2f / %.2f "
      "ms into a new one; floor %.2f ms (read), %.2f ms (read + write)\n",
      ours1_ms, ours_all_ms, all_threads, fresh1_ms, fresh_all_ms, floor_ms, floor_rw_ms);

  const DepthPatch ours = decoder1.decode(frames);
  const DepthPatch& truth = view.truth().depth;
  const DepthError ours_error = depthError(ours, truth);
  const std::string timing_note = format(
      "wall-clock median of %d interleaved rounds (ours on 1 and all threads, into a reused and a "
      "new patch, both floors and the stage split take turns) after a warm-up; "
      "FringeDecoder::decode(frames, patch) into a DepthPatch whose grids (depth, confidence, "
      "texture: %.1f MB) are reused from the last decode, as a stream of frame sets does: %.0f "
      "minor page faults per decode",
      kRounds, double(scratch.size()) / 1e6, faults_reused);
  const std::string cpu_note = format(
      "median CPU time of the decoding thread %.2f ms (floor %.2f ms): on a shared "
      "machine the wall clock also counts time the core spent on other processes",
      ms[2].cpu_ms, ms[0].cpu_ms);

  report.add(
      {"decode_1_thread", ours1_ms, "ms", "memory floor: read the 12 frames once, 1 thread",
       floor_ms,
       format("%s; DecodeOptions threads = 1; %s; %s. Goal 1: at most 5 ms per patch on one "
              "core: %s; %s. Goal 2: at most 4x the floor (ratio >= 0.25): %.2fx the floor, %s. %s",
              input.c_str(), timing_note.c_str(), cpu_note.c_str(), goal(ours1_ms <= 5).c_str(),
              targetGoal(decoder1.target(), ours1_ms).c_str(), ours1_ms / floor_ms,
              goal(ours1_ms <= 4 * floor_ms).c_str(), simd.text.c_str())});
  report.add({"decode_1_thread_cpu_time", ms[2].cpu_ms, "ms",
              "memory floor, CPU time of its thread", ms[0].cpu_ms,
              format("the decode_1_thread rounds timed by CPU time of the decoding thread "
                     "(CLOCK_THREAD_CPUTIME_ID) instead of the wall clock: what the decode costs "
                     "when the core is shared with other processes (the wall clock counts their "
                     "time too; a hyperthread sibling's load still slows it). Goal 1 by this "
                     "clock: %s; goal 2: %.2fx, %s",
                     goal(ms[2].cpu_ms <= 5).c_str(), ms[2].cpu_ms / ms[0].cpu_ms,
                     goal(ms[2].cpu_ms <= 4 * ms[0].cpu_ms).c_str())});
  report.add({"decode_all_threads", ours_all_ms, "ms", "ours, 1 thread", ours1_ms,
              format("DecodeOptions threads = 0: %d row bands on %d hardware threads; ratio = "
                     "speed-up over 1 thread (the machine gives at most %.2f, first row); %s. "
                     "Goal: at the read-plus-write floor (%.2f ms) within 1.2x: %.2fx, %s",
                     all_threads, all_threads, speedup, timing_note.c_str(), floor_rw_ms,
                     ours_all_ms / floor_rw_ms, goal(ours_all_ms <= 1.2 * floor_rw_ms).c_str())});
  report.add(
      {"decode_1_thread_new_patch", fresh1_ms, "ms",
       "memory floor: read the 12 frames once, 1 thread", floor_ms,
       format("FringeDecoder::decode(frames) returning a new DepthPatch each time (its grids "
              "allocated uninitialised, as the decode writes every value; "
              "%.0f minor page faults per decode once warm, as the allocator hands the "
              "freed blocks back); all threads: %.2f ms. Goal 1 (<= 5 ms) on this path: "
              "%s; goal 2 (<= 4x floor): %.2fx the floor, %s",
              faults_fresh, fresh_all_ms, goal(fresh1_ms <= 5).c_str(), fresh1_ms / floor_ms,
              goal(fresh1_ms <= 4 * floor_ms).c_str())});
  report.add({"memory_floor_12_frames", floor_ms, "ms", "", std::nullopt,
              format("read the %d frames (%.1f MB) once, 1 thread: a 64-bit word sum of every "
                     "byte (vectorised, kept through an atomic); %.1f GB/s; same run, "
                     "interleaved with the decodes",
                     sequence.count(), frame_mb, frame_mb / floor_ms)});
  report.add({"decode_1_thread_vs_read_write_floor", ours1_ms, "ms",
              "memory floor: read the 12 frames, write the patch once, 1 thread", floor_rw_ms,
              format("the floor above plus writing the %.1f MB the decoder outputs (depth, "
                     "confidence, texture) once (memset into memory reused every round)",
                     double(scratch.size()) / 1e6)});

  // ---- The scalar baseline ----
  const ScalarDecoder baseline(model, sequence);
  DepthPatch baseline_patch = baseline.decode(frames);
  const Timing baseline_time =
      interleaved(kBaselineReps, {[&] { baseline_patch = baseline.decode(frames); }})[0];
  const double baseline_ms = baseline_time.wall_ms;
  const DepthError baseline_error = depthError(baseline_patch, truth);
  std::printf("scalar baseline: %.1f ms\n", baseline_ms);
  report.add(
      {"decode_vs_scalar_baseline", ours1_ms, "ms",
       "plain scalar decoder (bench/decode/scalar_decoder.cpp), 1 thread", baseline_ms,
       format("baseline: per pixel std::atan2 of the 3 phases, A and B, the same masks, "
              "heterodyne 20,22,24 -> 220,264 -> 1320 with the same consistency test, column "
              "triangulation through the projector's pinhole model (projector distortion "
              "ignored); plain loops, default flags (-O3, no -ffast-math); median of %d runs "
              "after a warm-up (CPU time %.1f ms; ours %.2f ms). Ours 1 thread as above. Valid "
              "pixels: ours %zu, baseline %zu",
              kBaselineReps, baseline_time.cpu_ms, ms[2].cpu_ms, ours.validCount(),
              baseline_patch.validCount())});

  // ---- OpenCV contrib structured_light ----
  std::optional<double> opencv_ms;
#ifdef GRIDSCAN_BENCH_PEERS
  {
    // Three frames of the finest frequency, steps 0, 1, 2: shifts 0, pi/2, pi, and its PSP
    // formula takes the shift as a parameter.
    std::array<const std::uint8_t*, 3> images{};
    for (int k = 0; k < sequence.count(); ++k) {
      const PatternInfo& info = sequence.info(k);
      if (info.frequency == 0 && info.step < 3)
        images[std::size_t(info.step)] = std::get<Image8>(frames.frames[std::size_t(k)]).data();
    }
    const int proj_w = model.projector.intrinsics.width, proj_h = model.projector.intrinsics.height;
    const int periods = int(proj_w / spec.periods[0]);  // its period: width / periods, 20 px
    std::vector<float> unwrapped;
    const OpencvStructuredLightTimes cv = opencvSinusoidalPsp(
        images, width, height, proj_w, proj_h, periods, float(kPi / 2), kPeerReps, unwrapped);
    std::printf("OpenCV structured_light PSP: %.0f ms (phase map %.0f, unwrap %.0f)\n", cv.total_ms,
                cv.phase_map_ms, cv.unwrap_ms);
    opencv_ms = cv.total_ms;
    const double ratio = cv.total_ms / ours1_ms;
    report.add(
        {"decode_vs_opencv_structured_light", ours1_ms, "ms",
         format("OpenCV structured_light SinusoidalPattern PSP + unwrapPhaseMap (%d threads)",
                cv.threads),
         cv.total_ms,
         format("OpenCV 4.6 contrib: SinusoidalPattern params %dx%d (the projector), "
                "nbrOfPeriods %d (period %d px ~ our 20), shiftValue pi/2, methodId PSP; timed: "
                "computePhaseMap (shadow mask, per-image DFT band-pass, PSP atan2; %.0f ms) + "
                "unwrapPhaseMap (HistogramPhaseUnwrapping, spatial; %.0f ms), median of %d runs "
                "after a warm-up, fresh output Mats each run (process CPU time %.0f ms, ours %.2f "
                "ms). Input: 3 of our 12 camera frames (%dx%d 8-bit, the 20 px frequency, steps "
                "0-2) wrapped as cv::Mat, as it needs "
                "only images of equal size; it uses 3 frames to our 12 and yields only a "
                "relative phase (unwrapped from an arbitrary pixel, no projector coordinate, no "
                "depth), ours an absolute coordinate and a DepthPatch. Its shadow mask keeps "
                "%zu pixels. Ours: 1 thread as above. Goal 3: at least 150x: %.0fx, %s",
                proj_w, proj_h, periods, proj_w / periods, cv.phase_map_ms, cv.unwrap_ms, kPeerReps,
                cv.cpu_ms, ms[2].cpu_ms, width, height, cv.lit, ratio,
                goal(ratio >= 150).c_str())});
  }
#else
  std::printf("OpenCV structured_light: not built (GRIDSCAN_BENCH_PEERS is OFF), row skipped\n");
#endif

  // ---- Each target this CPU runs, forced, from the same rounds ----
  std::printf("%-8s %9s %7s %9s %7s %10s %8s %10s %8s\n", "target", "ms", "cpu ms", "floor ms",
              "x floor", "scalar ms", "x faster", "OpenCV ms", "x faster");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::string& t = targets[i];
    const Timing& time = ms[kFirstTarget + i];
    const double cv = opencv_ms.value_or(NAN);
    std::printf("%-8s %9.2f %7.2f %9.2f %7.2f %10.1f %8.1f %10.0f %8.0f\n", t.c_str(), time.wall_ms,
                time.cpu_ms, floor_ms, time.wall_ms / floor_ms, baseline_ms,
                baseline_ms / time.wall_ms, cv, cv / time.wall_ms);
    const std::string forced = format(
        "FringeDecoder with DecodeOptions{.threads = 1, .target = \"%s\"} (Highway target %s "
        "forced), into a reused patch, same interleaved rounds as decode_1_thread; CPU time "
        "%.2f ms",
        t.c_str(), t.c_str(), time.cpu_ms);
    report.add({"decode_" + t + "_1_thread", time.wall_ms, "ms",
                "memory floor: read the 12 frames once, 1 thread", floor_ms,
                format("%s. %s; within 4x of the floor: %.2fx, %s", forced.c_str(),
                       targetGoal(t, time.wall_ms).c_str(), time.wall_ms / floor_ms,
                       goal(time.wall_ms <= 4 * floor_ms).c_str())});
    report.add({"decode_" + t + "_vs_scalar_baseline", time.wall_ms, "ms",
                "plain scalar decoder (bench/decode/scalar_decoder.cpp), 1 thread", baseline_ms,
                forced});
    if (opencv_ms)
      report.add({"decode_" + t + "_vs_opencv_structured_light", time.wall_ms, "ms",
                  "OpenCV structured_light SinusoidalPattern PSP + unwrapPhaseMap", *opencv_ms,
                  format("%s; OpenCV as in decode_vs_opencv_structured_light. At least 150x: "
                         "%.0fx, %s",
                         forced.c_str(), *opencv_ms / time.wall_ms,
                         goal(*opencv_ms >= 150 * time.wall_ms).c_str())});
  }

  // ---- Other codecs, both orientations and 12-bit input, against the same floor ----
  {
    struct Case {
      const char* name;
      const char* sequence;
      int bit_depth;
    };
    const Case cases[] = {{"het_12bit", "het:steps=4;periods=20,22,24", 12},
                          {"nt_8bit", "nt:steps=4;periods=9,11,13", 8},
                          {"gray_8bit", "gray:steps=4;periods=16", 8},
                          {"het_vh_8bit", "het:steps=4;periods=20,22,24;orient=vh", 8},
                          {"nt_vh_8bit", "nt:steps=4;periods=9,11,13;orient=vh", 8},
                          {"gray_vh_8bit", "gray:steps=4;periods=16;orient=vh", 8}};
    // Each case by the dispatch's choice and by avx2 forced, where this CPU runs it.
    std::vector<std::string> case_targets = {""};
    if (std::find(targets.begin(), targets.end(), "avx2") != targets.end())
      case_targets.push_back("avx2");
    struct Decode {
      std::string name;
      const FrameSet* frames;
      FringeDecoder decoder;
      DepthPatch patch;
    };
    std::vector<FrameSet> case_frames;
    case_frames.reserve(std::size(cases));
    std::vector<Decode> decodes;
    for (const Case& c : cases) {
      sim::RigSpec case_rig;
      case_rig.camera.bit_depth = c.bit_depth;
      PatternSpec case_spec = PatternSequence::parse(c.sequence).spec();
      case_spec.gamma = case_rig.projector.gamma;
      const PatternSequence case_sequence(case_spec);
      const sim::ViewRenderer case_view(case_rig, sim::namedScene("sphere-on-plane"), 0);
      case_frames.push_back(sim::renderFrameSet(case_view, case_sequence, 1));
      for (const std::string& t : case_targets)
        decodes.push_back(
            {format("decode_%s_%s1_thread", c.name, t.empty() ? "" : (t + "_").c_str()),
             &case_frames.back(),
             FringeDecoder(case_rig.model(), case_sequence,
                           DecodeOptions{.threads = 1, .target = t}),
             DepthPatch(case_rig.model().camera)});
    }
    // The floor and heterodyne 8-bit (the goal's reference) in the same rounds.
    std::vector<std::function<void()>> case_runs = {[&] { readOnce(frame_bytes, {}); },
                                                    [&] { decoder1.decode(frames, reused1); }};
    for (Decode& d : decodes) case_runs.push_back([&d] { d.decoder.decode(*d.frames, d.patch); });
    const std::vector<Timing> case_ms = interleaved(kRounds / 2, case_runs);
    const double case_floor_ms = case_ms[0].wall_ms, het_ms = case_ms[1].wall_ms;
    // Each run reads other frames (15.7 to 31.5 MB) than the one before, so less of them is still
    // in the cache than in decode_1_thread's rounds.
    report.add({"decode_het_8bit_with_the_other_sequences_1_thread", het_ms, "ms",
                "memory floor: read the 12 8-bit frames once, 1 thread", case_floor_ms,
                format("decode_1_thread again, in the rounds of the sequences below (their goal's "
                       "reference), each run reading other frames than the run before; CPU time "
                       "%.2f ms",
                       case_ms[1].cpu_ms)});
    for (std::size_t i = 0; i < decodes.size(); ++i) {
      const Decode& d = decodes[i];
      const Timing& time = case_ms[i + 2];
      std::printf("%s: %.2f ms, CPU %.2f ms (%s)\n", d.name.c_str(), time.wall_ms, time.cpu_ms,
                  d.decoder.target().c_str());
      report.add(
          {d.name, time.wall_ms, "ms", "memory floor: read the 12 8-bit frames once, 1 thread",
           case_floor_ms,
           format("\"%s\", %d frames of %d bits, sphere-on-plane view 0, 1 thread, into a reused "
                  "patch, median of %d rounds interleaved with the floor and heterodyne 8-bit by "
                  "the dispatch's target; decoded by the kernel, target %s%s (CPU time %.2f ms, "
                  "valid %zu). Goal: within 1.5x of heterodyne 8-bit (%.2f ms, CPU %.2f ms): "
                  "%.2fx, %s",
                  d.decoder.sequence().text().c_str(), d.decoder.sequence().count(),
                  d.frames->bit_depth, kRounds / 2, d.decoder.target().c_str(),
                  d.decoder.options().target.empty() ? " (the dispatch's choice)" : " (forced)",
                  time.cpu_ms, d.patch.validCount(), het_ms, case_ms[1].cpu_ms,
                  time.wall_ms / het_ms, goal(time.wall_ms <= 1.5 * het_ms).c_str())});
    }
  }

  // ---- What the decoder yields ----
  report.add({"decode_acquisition_ratio", ours.acquisitionRatio(), "e", "", std::nullopt,
              format("valid points over sensor pixels of the decoded patch (%zu of %d); the "
                     "simulator's truth (lit and visible pixels) has e = %.4f; the scalar "
                     "baseline %.4f",
                     ours.validCount(), width * height, truth.acquisitionRatio(),
                     baseline_patch.acquisitionRatio())});
  report.add({"decode_depth_error_median", ours_error.median, "mm",
              "plain scalar decoder, its median error", baseline_error.median,
              format("median |depth - true depth| over the pixels valid in both: ours %zu "
                     "pixels, %zu over 1 mm; baseline %zu pixels, %zu over 1 mm (it ignores the "
                     "projector's distortion)",
                     ours_error.compared, ours_error.over_1mm, baseline_error.compared,
                     baseline_error.over_1mm)});
  report.add({"decode_simd_clone", double(simd.level), "x86-64 level", "", std::nullopt,
              simd.text + "; which loops vectorise was checked by building pipeline/decode "
                          "with -fopt-info-vec-optimized by hand (not automated here)"});

  // ---- Per-stage split ----
  const double stage_phase = stages.phaseMs(), stage_unwrap = stages.unwrapMs(),
               stage_triangulate = stages.triangulateMs();
  const double stage_sum = stage_phase + stage_unwrap + stage_triangulate;
  const std::string stage_note = format(
      "the decoder's row passes (pipeline/decode internals, the path of a decode with DecodeMaps; "
      "without them the Highway kernel decodes, decode_1_thread_vs_row_passes), called per row as "
      "FringeDecoder::decode calls them, 1 thread, each stage's time summed over the %d rows "
      "(a clock read between stages), median of the %d interleaved rounds; the stages add up to "
      "%.2f ms of the row passes' whole decode's %.2f ms",
      height, kRounds, stage_sum, ms[7].wall_ms);
  report.add({"decode_stage_phase", stage_phase, "ms", "", std::nullopt,
              "per frequency: its 4 frame rows converted to float in L1, then one pass for S, C, "
              "sum, peak, atan2, A, B^2 (PhaseShiftRow::run); " +
                  stage_note});
  report.add({"decode_stage_unwrap", stage_unwrap, "ms", "", std::nullopt,
              "which 16-pixel chunks the masks leave (liveChunks), then heterodyne temporal "
              "unwrapping of those (TemporalUnwrap::unwrapRow); " +
                  stage_note});
  report.add({"decode_stage_triangulate", stage_triangulate, "ms", "", std::nullopt,
              format("column triangulation of the live chunks with %d Newton steps for the "
                     "projector's distortion (ProjectorTriangulation::columnRow); ",
                     stages.newtonSteps()) +
                  stage_note});
  const double row_passes_ms = ms[7].wall_ms;
  report.add(
      {"decode_stage_rest", row_passes_ms - ms[6].wall_ms, "ms", "", std::nullopt,
       format("the row passes' whole 1-thread decode with DecodeMaps (%.2f ms) minus the stage "
              "split's pass (%.2f ms, its clock reads included), same rounds: the last pass "
              "(masks, status, NaN for invalid depth, A and B scaled), writing the outputs and "
              "the maps to their grids in memory where the split keeps them in row buffers in L1; "
              "the same by CPU time of the thread: %.2f - %.2f = %.2f ms",
              row_passes_ms, ms[6].wall_ms, ms[7].cpu_ms, ms[6].cpu_ms,
              ms[7].cpu_ms - ms[6].cpu_ms)});
  report.add({"decode_1_thread_vs_row_passes", ours1_ms, "ms",
              "the row passes with DecodeMaps (wrapped phases, projector coordinates, status), "
              "1 thread",
              row_passes_ms,
              "the decode without DecodeMaps takes the one-pass Highway kernel "
              "(pipeline/decode/internal/decode_kernel.h); asked for the maps, the decoder runs "
              "its row passes, which the stage split above times"});

  report.write(out_path);
  return 0;
}

}  // namespace gridscan::bench

int main(int argc, char** argv) {
  return gridscan::bench::run(argc > 1 ? argv[1] : "build/bench/decode.json");
}
