// ViewRenderer: the camera images of one view of a scene, for any pattern, and the truth.
//
// Construction ray-casts once (every camera pixel's ray from the CameraModel's ray table: the
// nearest surface, its normal, its projector coordinates through the projector's lens model, and a
// shadow ray to the projector) and keeps per-pixel shading terms. render() is then a cheap shading
// step per pattern: the projector's light (the pattern's levels through the projector's gamma,
// black level and contrast, blurred by its defocus) looked up at the pixel's projector coordinate,
// times albedo and geometry, plus ambient, with sensor noise, saturation and quantisation
// (the radiometry is in docs/simulator.md). No interreflections.
//
// render() is const and safe to call from several threads at once. Noise is reproducible: the same
// (pattern index, seed) gives the same image; different indices or seeds give independent noise.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/rig_spec.h"
#include "sim/scene/scene.h"

namespace gridscan::sim {

enum class PixelState : std::uint8_t {
  kNoSurface = 0,  // the ray hits nothing
  kUnlit = 1,      // a surface, but in projector shadow, facing away from it or outside its image
  kValid = 2,      // lit and visible: a scanner should measure it
};

struct ViewTruth {
  DepthPatch depth;         // camera-frame z (mm), NaN where not kValid; pose = camera_to_world
  Grid<float> projector_u;  // (u_p, v_p) of the surface point, NaN where not kValid
  Grid<float> projector_v;
  Grid<std::array<float, 3>>
      normal;  // unit, camera frame, towards the camera; NaN where not kValid
  Grid<PixelState> state;

  bool valid(int u, int v) const { return state(u, v) == PixelState::kValid; }
};

class ViewRenderer {
 public:
  // Validates the rig (gridscan::Error) and ray-casts the view, using all cores.
  ViewRenderer(const RigSpec& rig, const Scene& scene, const Pose& camera_to_world);
  // View `view` of the scene (gridscan::Error when out of range).
  ViewRenderer(const RigSpec& rig, const Scene& scene, int view);
  ~ViewRenderer();
  ViewRenderer(ViewRenderer&&) noexcept;
  ViewRenderer& operator=(ViewRenderer&&) noexcept;

  // The camera image of pattern k: Image8 for an 8-bit camera, Image16 (0..4095) for 12-bit.
  // Throws gridscan::Error when k is out of range or the sequence's size is not the projector's.
  FrameImage render(const PatternSequence& sequence, int k, std::uint64_t noise_seed) const;
  // The same into caller memory of the camera's size: GridView<uint8_t> needs an 8-bit camera,
  // GridView<uint16_t> a 12-bit one (gridscan::Error otherwise).
  void render(const PatternSequence& sequence, int k, std::uint64_t noise_seed,
              GridView<std::uint8_t> out) const;
  void render(const PatternSequence& sequence, int k, std::uint64_t noise_seed,
              GridView<std::uint16_t> out) const;
  // The projector showing one drive value everywhere (0 = dark, 1 = white), with the noise of
  // pattern index -1: a white image for board detection, a dark one while the projector is off.
  FrameImage renderFlat(double drive, std::uint64_t noise_seed) const;

  // Takes rig's sensor and light settings (exposure, gain, bit depth, noise, gamma, blur, levels,
  // ambient) without casting again. Its geometry must be the cast one (gridscan::Error otherwise).
  void setShading(const RigSpec& rig);

  const ViewTruth& truth() const;
  const RigSpec& rig() const;
  const Pose& cameraToWorld() const;

  struct State;  // the cast view; defined in view_renderer.cpp

 private:
  std::unique_ptr<State> state_;
};

}  // namespace gridscan::sim
