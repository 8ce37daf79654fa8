// PatternSequence: what the projector shows, as one value read by the pattern generator, the
// projector drivers, the simulator and the decoder. It holds the pattern maths; nothing else
// computes a fringe.
//
// Conventions. A projector pixel (u_p, v_p) = (column, row) has its centre at integer coordinates.
// A pattern varies along one axis only: kU (vertical fringes, the default) or kV (horizontal).
// Along that axis, with c = u_p or v_p and P a period in projector pixels:
//   phase pattern, step n of N:  I = 1/2 + 1/2 cos(2 pi c / P - delta_n),  delta_n = 2 pi n / N
//   Gray bit b (0 = most significant) of G: I = bit (G-1-b) of gray(k), fringe order
//                                k = floor(c / P) clamped to 0..K-1, K = ceil(extent / P)
//   complementary Gray bit (b = G):  I = lowest bit of gray(floor(2 c / P)); with the G bits, the
//                                (G+1)-bit Gray code of the half-period order
// docs/simulator.md says how a decoder reads them. The drive value sent to the projector is
// I^(1/gamma) (gamma pre-compensation; gamma = 1 is none), quantised to 0..2^bits-1.
//
// Order of the patterns: for each axis used (kU, then kV): for the Gray codec its G Gray bits then
// the complementary bit, then for each period (in the given order) its N steps. With white=1 a
// last pattern lights every projector pixel at full drive (kind kWhite, axis kU): the board under
// flat light that a calibration capture needs beside its fringes (docs/calibration.md); decoders
// skip it.
//
// Text form, for configs, file metadata and the wire (every field written, so it round-trips):
//   het:steps=4;periods=20,22,24;orient=v;bits=8;gamma=1;size=912x1140
// codec: het (multi-frequency heterodyne), nt (number-theoretic: pairwise coprime integer
// periods), gray (Gray code plus complementary Gray code plus phase shift, exactly one period).
// orient: v, h or vh. white: 0 or 1; written only when 1, so that every sequence without it keeps
// its text. Omitted fields take the PatternSpec defaults below (periods: the codec's).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/grid.h"

namespace gridscan {

enum class PatternCodec { kHeterodyne, kNumberTheoretic, kGrayPhase };
enum class FringeOrientation { kVertical, kHorizontal, kBoth };
// The projector axis a pattern varies along: kU for vertical fringes, kV for horizontal ones.
enum class PatternAxis { kU, kV };
enum class PatternKind { kPhase, kGray, kWhite };
// "phase", "gray" or "white".
const char* patternKindName(PatternKind kind);

struct PatternSpec {
  PatternCodec codec = PatternCodec::kHeterodyne;
  int steps = 4;                            // N, 3..64
  std::vector<double> periods{20, 22, 24};  // projector pixels
  FringeOrientation orientation = FringeOrientation::kVertical;
  int bits = 8;        // 8, 10 or 12
  double gamma = 1.0;  // pre-compensated projector gamma, 0.2..5; 1 = none
  int width = 912;     // the projector resolution the codes must cover
  int height = 1140;
  bool white = false;  // a full-white pattern after the fringes
  bool operator==(const PatternSpec&) const = default;
};

// The codec's default periods: het 20,22,24 (synthetic period 1320); nt 9,11,13 (range 1287);
// gray 16.
std::vector<double> defaultPeriods(PatternCodec codec);

struct PatternInfo {
  PatternKind kind = PatternKind::kPhase;
  PatternAxis axis = PatternAxis::kU;
  int frequency = -1;       // phase: index into periods; gray: -1
  int step = -1;            // phase: n in 0..N-1; gray: -1
  double phase_offset = 0;  // phase: delta_n (radians); gray: 0
  double period = 0;        // projector pixels (gray: the phase period its orders count; white: 0)
  int gray_bit = -1;        // gray: 0..G-1 the code, G the complementary bit; phase: -1
  bool operator==(const PatternInfo&) const = default;
};

class PatternSequence {
 public:
  // Validates (gridscan::Error naming the field): steps, bits, gamma and size in range; periods
  // >= 2 px; het: 2..8 strictly ascending periods whose synthetic period covers each axis used;
  // nt: 2..8 pairwise coprime integer periods whose product covers each axis used; gray: one
  // period shorter than each axis used, at most 16 Gray bits.
  explicit PatternSequence(PatternSpec spec = {});

  // Parses the text form; errors quote the text and name the field and the valid values.
  static PatternSequence parse(std::string_view text);
  std::string text() const;

  const PatternSpec& spec() const { return spec_; }
  int count() const { return int(patterns_.size()); }
  // Throws gridscan::Error when k is outside 0..count()-1.
  const PatternInfo& info(int k) const;
  const std::vector<PatternInfo>& patterns() const { return patterns_; }
  // The white pattern's index (the last), or -1 without white=1.
  int whiteIndex() const { return spec_.white ? count() - 1 : -1; }
  // The same sequence without its white pattern: the fringes a decoder reads.
  PatternSequence withoutWhite() const;
  std::vector<PatternAxis> axes() const;
  // Projector pixels along `axis`: width for kU, height for kV.
  int extent(PatternAxis axis) const;
  int maxLevel() const { return (1 << spec_.bits) - 1; }

  // Gray codec: G, the number of Gray bits (without the complementary one) covering `axis`.
  int grayBits(PatternAxis axis) const;
  // The span of projector coordinates the codes tell apart: het the synthetic period (adjacent
  // periods beat level by level: 20,22,24 -> 220,264 -> 1320); nt the product of the periods;
  // gray 2^G times the period, G the Gray bits for `axis`.
  double unambiguousRange(PatternAxis axis) const;
  static double beatPeriod(double a, double b) { return a * b / (b > a ? b - a : a - b); }

  // Pattern k's drive value at the continuous projector coordinate, in [0, 1], after gamma
  // pre-compensation and before quantisation.
  double intensity(int k, double u_p, double v_p) const;
  // Pattern k quantised, at projector pixel centre (u, v): 0..maxLevel().
  std::uint16_t level(int k, int u, int v) const;
  // Pattern k's levels along its axis, one per projector column (kU) or row (kV): the pattern
  // image is this profile repeated across the other axis.
  std::vector<std::uint16_t> profile(int k) const;
  // The whole projector image of pattern k, width x height levels 0..maxLevel().
  Image16 image(int k) const;

  static std::uint32_t grayEncode(std::uint32_t binary) { return binary ^ (binary >> 1); }
  static std::uint32_t grayDecode(std::uint32_t gray);

  bool operator==(const PatternSequence& other) const { return spec_ == other.spec_; }

 private:
  double ideal(const PatternInfo& info, double c) const;

  PatternSpec spec_;
  std::vector<PatternInfo> patterns_;
};

}  // namespace gridscan
