#include "pipeline/patterns/pattern_sequence.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan {
namespace {

constexpr std::pair<PatternCodec, std::string_view> kCodecNames[] = {
    {PatternCodec::kHeterodyne, "het"},
    {PatternCodec::kNumberTheoretic, "nt"},
    {PatternCodec::kGrayPhase, "gray"},
};
constexpr std::pair<FringeOrientation, std::string_view> kOrientNames[] = {
    {FringeOrientation::kVertical, "v"},
    {FringeOrientation::kHorizontal, "h"},
    {FringeOrientation::kBoth, "vh"},
};
constexpr std::string_view kKeys = "steps, periods, orient, bits, gamma, size, white";

std::string_view codecName(PatternCodec codec) {
  for (const auto& [c, name] : kCodecNames)
    if (c == codec) return name;
  return "?";
}

std::string formatPeriods(const std::vector<double>& periods) {
  std::string out;
  for (std::size_t i = 0; i < periods.size(); ++i) out += (i ? "," : "") + formatNumber(periods[i]);
  return out;
}

// Every level-to-level reduction of the heterodyne: adjacent periods beat until one remains.
double syntheticPeriod(std::vector<double> periods) {
  while (periods.size() > 1) {
    for (std::size_t i = 0; i + 1 < periods.size(); ++i)
      periods[i] = PatternSequence::beatPeriod(periods[i], periods[i + 1]);
    periods.pop_back();
  }
  return periods[0];
}

int grayBitsFor(double period, int extent) {
  const int orders = int(std::ceil(extent / period));
  int bits = 0;
  while ((1 << bits) < orders) ++bits;
  return bits;
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  [[noreturn]] void fail(std::string_view field, const std::string& problem) const {
    throw Error("pattern sequence \"" + std::string(text_) + "\": " + std::string(field) + ": " +
                problem);
  }

  int integer(std::string_view key, std::string_view value) const {
    int out = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), out);
    if (ec != std::errc() || end != value.data() + value.size())
      fail(key, "expected an integer, got \"" + std::string(value) + "\"");
    return out;
  }

  double number(std::string_view key, std::string_view value) const {
    double out = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), out);
    if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(out))
      fail(key, "expected a number, got \"" + std::string(value) + "\"");
    return out;
  }

  PatternSpec parse() const {
    PatternSpec spec;
    const std::size_t colon = text_.find(':');
    const std::string_view codec = text_.substr(0, colon);
    bool known = false;
    for (const auto& [c, name] : kCodecNames)
      if (codec == name) spec.codec = c, known = true;
    if (!known)
      fail("codec", "unknown codec \"" + std::string(codec) + "\" (valid: het, nt, gray)");
    spec.periods = defaultPeriods(spec.codec);
    if (colon == std::string_view::npos) return spec;

    std::vector<std::string_view> seen;
    std::string_view rest = text_.substr(colon + 1);
    while (!rest.empty()) {
      const std::size_t semi = rest.find(';');
      const std::string_view field = rest.substr(0, semi);
      rest = semi == std::string_view::npos ? std::string_view() : rest.substr(semi + 1);
      const std::size_t eq = field.find('=');
      if (eq == std::string_view::npos)
        fail(field, "expected key=value (keys: " + std::string(kKeys) + ")");
      const std::string_view key = field.substr(0, eq), value = field.substr(eq + 1);
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail(key, "given twice");
      seen.push_back(key);
      if (key == "steps") {
        spec.steps = integer(key, value);
      } else if (key == "bits") {
        spec.bits = integer(key, value);
      } else if (key == "gamma") {
        spec.gamma = number(key, value);
      } else if (key == "periods") {
        spec.periods.clear();
        std::string_view list = value;
        while (true) {
          const std::size_t comma = list.find(',');
          spec.periods.push_back(number(key, list.substr(0, comma)));
          if (comma == std::string_view::npos) break;
          list = list.substr(comma + 1);
        }
      } else if (key == "orient") {
        bool found = false;
        for (const auto& [o, name] : kOrientNames)
          if (value == name) spec.orientation = o, found = true;
        if (!found) fail(key, "expected v, h or vh, got \"" + std::string(value) + "\"");
      } else if (key == "white") {
        if (value != "0" && value != "1")
          fail(key, "expected 0 or 1, got \"" + std::string(value) + "\"");
        spec.white = value == "1";
      } else if (key == "size") {
        const std::size_t x = value.find('x');
        if (x == std::string_view::npos)
          fail(key, "expected WIDTHxHEIGHT, got \"" + std::string(value) + "\"");
        spec.width = integer(key, value.substr(0, x));
        spec.height = integer(key, value.substr(x + 1));
      } else {
        fail(key, "unknown key (valid: " + std::string(kKeys) + ")");
      }
    }
    return spec;
  }

 private:
  std::string_view text_;
};

std::string specText(const PatternSpec& spec) {
  std::string orient;
  for (const auto& [o, name] : kOrientNames)
    if (o == spec.orientation) orient = name;
  return std::string(codecName(spec.codec)) + ":steps=" + std::to_string(spec.steps) +
         ";periods=" + formatPeriods(spec.periods) + ";orient=" + orient +
         ";bits=" + std::to_string(spec.bits) + ";gamma=" + formatNumber(spec.gamma) +
         ";size=" + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
         (spec.white ? ";white=1" : "");
}

// `text` is how errors quote the sequence: as the user wrote it, or the canonical form.
void validate(const PatternSpec& spec, std::string_view text) {
  const std::string name = "pattern sequence \"" + std::string(text) + "\"";
  auto fail = [&](std::string_view field, const std::string& problem) {
    throw Error(name + ": " + std::string(field) + ": " + problem);
  };
  if (spec.steps < 3 || spec.steps > 64)
    fail("steps", "expected 3..64, got " + std::to_string(spec.steps));
  if (spec.bits != 8 && spec.bits != 10 && spec.bits != 12)
    fail("bits", "expected 8, 10 or 12, got " + std::to_string(spec.bits));
  if (!(spec.gamma >= 0.2 && spec.gamma <= 5))
    fail("gamma", "expected 0.2..5, got " + formatNumber(spec.gamma));
  if (spec.width < 1 || spec.height < 1 || spec.width > 16384 || spec.height > 16384)
    fail("size", "expected 1..16384 each way, got " + std::to_string(spec.width) + "x" +
                     std::to_string(spec.height));
  for (double p : spec.periods)
    if (!(p >= 2 && p <= 1e6))
      fail("periods", "each must be 2..1e6 pixels, got " + formatNumber(p));

  std::vector<int> extents;
  if (spec.orientation != FringeOrientation::kHorizontal) extents.push_back(spec.width);
  if (spec.orientation != FringeOrientation::kVertical) extents.push_back(spec.height);
  const int extent = *std::max_element(extents.begin(), extents.end());
  const std::string covers = " must cover the projector's " + std::to_string(extent) + " pixels";
  const std::size_t f = spec.periods.size();

  switch (spec.codec) {
    case PatternCodec::kHeterodyne: {
      if (f < 2 || f > 8) fail("periods", "het needs 2..8 periods, got " + std::to_string(f));
      for (std::size_t i = 1; i < f; ++i)
        if (!(spec.periods[i] > spec.periods[i - 1]))
          fail("periods", "het periods must be strictly ascending");
      const double synthetic = syntheticPeriod(spec.periods);
      if (!std::isfinite(synthetic))
        fail("periods", "two beat periods are equal, so their beat has no phase");
      if (synthetic < extent)
        fail("periods", "the synthetic period " + formatNumber(synthetic) + covers);
      break;
    }
    case PatternCodec::kNumberTheoretic: {
      if (f < 2 || f > 8) fail("periods", "nt needs 2..8 periods, got " + std::to_string(f));
      double product = 1;
      for (std::size_t i = 0; i < f; ++i) {
        if (spec.periods[i] != std::floor(spec.periods[i]))
          fail("periods", "nt periods must be integers, got " + formatNumber(spec.periods[i]));
        for (std::size_t j = 0; j < i; ++j)
          if (std::gcd(long(spec.periods[i]), long(spec.periods[j])) != 1)
            fail("periods", "nt periods must be pairwise coprime, " +
                                formatNumber(spec.periods[j]) + " and " +
                                formatNumber(spec.periods[i]) + " are not");
        product *= spec.periods[i];
      }
      if (product < extent) fail("periods", "their product " + formatNumber(product) + covers);
      break;
    }
    case PatternCodec::kGrayPhase: {
      if (f != 1) fail("periods", "gray needs exactly one period, got " + std::to_string(f));
      if (spec.periods[0] >= extent)
        fail("periods", "the gray period must be shorter than the projector's " +
                            std::to_string(extent) + " pixels");
      if (grayBitsFor(spec.periods[0], extent) > 16)
        fail("periods", "the gray period needs more than 16 Gray bits");
      break;
    }
  }
}

}  // namespace

const char* patternKindName(PatternKind kind) {
  switch (kind) {
    case PatternKind::kPhase:
      return "phase";
    case PatternKind::kGray:
      return "gray";
    case PatternKind::kWhite:
      return "white";
  }
  return "?";
}

std::vector<double> defaultPeriods(PatternCodec codec) {
  switch (codec) {
    case PatternCodec::kHeterodyne:
      return {20, 22, 24};
    case PatternCodec::kNumberTheoretic:
      return {9, 11, 13};
    case PatternCodec::kGrayPhase:
      return {16};
  }
  return {};
}

PatternSequence::PatternSequence(PatternSpec spec) : spec_(std::move(spec)) {
  validate(spec_, specText(spec_));
  for (PatternAxis axis : axes()) {
    PatternInfo info;
    info.axis = axis;
    if (spec_.codec == PatternCodec::kGrayPhase) {
      info.kind = PatternKind::kGray;
      info.period = spec_.periods[0];
      for (int b = 0; b <= grayBits(axis); ++b) {
        info.gray_bit = b;
        patterns_.push_back(info);
      }
      info.gray_bit = -1;
    }
    info.kind = PatternKind::kPhase;
    for (int f = 0; f < int(spec_.periods.size()); ++f)
      for (int n = 0; n < spec_.steps; ++n) {
        info.frequency = f;
        info.step = n;
        info.period = spec_.periods[std::size_t(f)];
        info.phase_offset = 2 * std::numbers::pi * n / spec_.steps;
        patterns_.push_back(info);
      }
  }
  if (spec_.white) {
    PatternInfo white;
    white.kind = PatternKind::kWhite;
    patterns_.push_back(white);
  }
}

PatternSequence PatternSequence::withoutWhite() const {
  PatternSpec spec = spec_;
  spec.white = false;
  return PatternSequence(spec);
}

PatternSequence PatternSequence::parse(std::string_view text) {
  const PatternSpec spec = Parser(text).parse();
  validate(spec, text);
  return PatternSequence(spec);
}

std::string PatternSequence::text() const {
  return specText(spec_);
}

const PatternInfo& PatternSequence::info(int k) const {
  if (k < 0 || k >= count())
    throw Error("pattern index " + std::to_string(k) + " is outside 0.." +
                std::to_string(count() - 1) + " of pattern sequence \"" + text() + "\"");
  return patterns_[std::size_t(k)];
}

std::vector<PatternAxis> PatternSequence::axes() const {
  switch (spec_.orientation) {
    case FringeOrientation::kVertical:
      return {PatternAxis::kU};
    case FringeOrientation::kHorizontal:
      return {PatternAxis::kV};
    case FringeOrientation::kBoth:
      return {PatternAxis::kU, PatternAxis::kV};
  }
  return {};
}

int PatternSequence::extent(PatternAxis axis) const {
  return axis == PatternAxis::kU ? spec_.width : spec_.height;
}

int PatternSequence::grayBits(PatternAxis axis) const {
  if (spec_.codec != PatternCodec::kGrayPhase) return 0;
  return grayBitsFor(spec_.periods[0], extent(axis));
}

double PatternSequence::unambiguousRange(PatternAxis axis) const {
  switch (spec_.codec) {
    case PatternCodec::kHeterodyne:
      return syntheticPeriod(spec_.periods);
    case PatternCodec::kNumberTheoretic: {
      double product = 1;
      for (double p : spec_.periods) product *= p;
      return product;
    }
    case PatternCodec::kGrayPhase:
      return std::ldexp(spec_.periods[0], grayBits(axis));
  }
  return 0;
}

std::uint32_t PatternSequence::grayDecode(std::uint32_t gray) {
  for (std::uint32_t shift = 1; shift < 32; shift <<= 1) gray ^= gray >> shift;
  return gray;
}

double PatternSequence::ideal(const PatternInfo& info, double c) const {
  if (info.kind == PatternKind::kWhite) return 1;
  if (info.kind == PatternKind::kPhase)
    return 0.5 + 0.5 * std::cos(2 * std::numbers::pi * c / info.period - info.phase_offset);
  const int bits = grayBits(info.axis);
  const int orders = int(std::ceil(extent(info.axis) / info.period));
  if (info.gray_bit < bits) {
    const int order = std::clamp(int(std::floor(c / info.period)), 0, orders - 1);
    return (grayEncode(std::uint32_t(order)) >> (bits - 1 - info.gray_bit)) & 1u;
  }
  const int half_order = std::clamp(int(std::floor(2 * c / info.period)), 0, 2 * orders - 1);
  return grayEncode(std::uint32_t(half_order)) & 1u;
}

double PatternSequence::intensity(int k, double u_p, double v_p) const {
  const PatternInfo& pattern = info(k);
  const double value = ideal(pattern, pattern.axis == PatternAxis::kU ? u_p : v_p);
  return spec_.gamma == 1 ? value : std::pow(value, 1 / spec_.gamma);
}

std::uint16_t PatternSequence::level(int k, int u, int v) const {
  return std::uint16_t(std::lround(intensity(k, u, v) * maxLevel()));
}

std::vector<std::uint16_t> PatternSequence::profile(int k) const {
  const PatternInfo& pattern = info(k);
  std::vector<std::uint16_t> out(std::size_t(extent(pattern.axis)));
  for (int c = 0; c < int(out.size()); ++c) out[std::size_t(c)] = level(k, c, c);
  return out;
}

Image16 PatternSequence::image(int k) const {
  const std::vector<std::uint16_t> line = profile(k);
  const bool along_u = info(k).axis == PatternAxis::kU;
  Image16 out(spec_.width, spec_.height);
  for (int v = 0; v < spec_.height; ++v) {
    std::uint16_t* row = out.row(v);
    for (int u = 0; u < spec_.width; ++u) row[u] = line[std::size_t(along_u ? u : v)];
  }
  return out;
}

}  // namespace gridscan
