#include "sim/scene/named_scenes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"
#include "sim/board_session.h"
#include "sim/scene/views.h"
#include "sim/sphere_on_plane.h"

namespace gridscan::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

// The key=value options of a scene spec: each read at most once, with a default and a range;
// keys the scene does not know are rejected with the list of those it does.
class Options {
 public:
  Options(std::string_view spec, std::string_view text, const std::vector<std::string>& keys)
      : spec_(spec) {
    std::string valid;
    for (const std::string& key : keys) valid += (valid.empty() ? "" : ", ") + key;
    while (!text.empty()) {
      const std::size_t semi = text.find(';');
      const std::string_view field = text.substr(0, semi);
      text = semi == std::string_view::npos ? std::string_view() : text.substr(semi + 1);
      const std::size_t eq = field.find('=');
      const std::string key(field.substr(0, eq));
      if (eq == std::string_view::npos) fail(key, "expected key=value (keys: " + valid + ")");
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        fail(key, "unknown key (valid: " + valid + ")");
      if (!values_.emplace(key, std::string(field.substr(eq + 1))).second) fail(key, "given twice");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error("scene \"" + spec_ + "\": " + key + ": " + problem);
  }

  double number(const std::string& key, double fallback, double lo, double hi) const {
    return numbers(key, {fallback}, ',', lo, hi)[0];
  }

  int integer(const std::string& key, int fallback, int lo, int hi) const {
    const auto found = values_.find(key);
    if (found == values_.end()) return fallback;
    int value = 0;
    const std::string& text = found->second;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < lo || value > hi)
      fail(key, "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                    ", got \"" + text + "\"");
    return value;
  }

  // As many numbers as `fallback` holds, separated by `separator` ("20,10" or "400x300"), each
  // in lo..hi.
  std::vector<double> numbers(const std::string& key, std::vector<double> fallback, char separator,
                              double lo, double hi) const {
    const auto found = values_.find(key);
    if (found == values_.end()) return fallback;
    const std::string expected =
        "expected " +
        (fallback.size() == 1 ? std::string("a number")
                              : std::to_string(fallback.size()) + " numbers separated by '" +
                                    std::string(1, separator) + "', each") +
        " in " + formatNumber(lo) + ".." + formatNumber(hi) + ", got \"" + found->second + "\"";
    std::vector<double> out;
    std::string_view rest = found->second;
    while (true) {
      const std::size_t sep = rest.find(separator);
      const std::string_view item = rest.substr(0, sep);
      double value = 0;
      const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
      if (ec != std::errc() || end != item.data() + item.size() || !(value >= lo && value <= hi))
        fail(key, expected);
      out.push_back(value);
      if (sep == std::string_view::npos) break;
      rest = rest.substr(sep + 1);
    }
    if (out.size() != fallback.size()) fail(key, expected);
    return out;
  }

 private:
  std::string spec_;
  std::map<std::string, std::string> values_;
};

// A plane-like subject `distance` mm along the camera axis, tilted by (about x, about y) degrees.
Pose facingPose(double distance, const std::vector<double>& tilt) {
  Pose pose;
  pose.rotation = (Eigen::AngleAxisd(tilt[0] * kDegree, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(tilt[1] * kDegree, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  pose.translation = {0, 0, distance};
  return pose;
}

// Views of a subject straight ahead at `centre`, spread over `arc` about the camera's vertical.
std::vector<Pose> frontViews(const Options& options, const Eigen::Vector3d& centre) {
  const int n = options.integer("views", 1, 1, 360);
  const double arc = options.number("arc", 40, 0, 120) * kDegree;
  return arcViews(Pose::identity(), centre, -Eigen::Vector3d::UnitY(), n, arc);
}

Scene planeScene(const Options& options) {
  const double distance = options.number("distance", 400, 50, 5000);
  const auto size = options.numbers("size", {400, 400}, 'x', 1, 1e5);
  Scene scene;
  scene.objects.push_back({"plane", Plane{size[0] / 2, size[1] / 2},
                           facingPose(distance, options.numbers("tilt", {0, 0}, ',', -80, 80)),
                           options.number("albedo", 0.8, 0, 1)});
  scene.views = frontViews(options, {0, 0, distance});
  return scene;
}

Scene sphereOnPlaneScene(const Options& options) {
  const SphereOnPlane geometry;
  const double albedo = options.number("albedo", 0.8, 0, 1);
  Scene scene;
  Pose sphere_pose, plane_pose;
  sphere_pose.translation = geometry.sphere_centre;
  plane_pose.translation = {0, 0, geometry.plane_z};
  scene.objects.push_back({"sphere", Sphere{geometry.sphere_radius}, sphere_pose, albedo});
  scene.objects.push_back(
      {"plane", Plane{geometry.plane_half_width, geometry.plane_half_height}, plane_pose, albedo});
  scene.views = frontViews(options, geometry.sphere_centre);
  return scene;
}

Scene boardScene(const Options& options) {
  Checkerboard board;
  board.cols = options.integer("cols", board.cols, 2, 100);
  board.rows = options.integer("rows", board.rows, 2, 100);
  board.square_mm = options.number("square", board.square_mm, 0.1, 1000);
  const double margin = options.number("margin", 10, 0, 1000);
  const double distance = options.number("distance", 400, 50, 5000);
  Scene scene;
  scene.objects.push_back(
      {"board",
       Plane{board.cols * board.square_mm / 2 + margin, board.rows * board.square_mm / 2 + margin},
       facingPose(distance, options.numbers("tilt", {0, 0}, ',', -80, 80)), board});
  scene.views = frontViews(options, {0, 0, distance});
  return scene;
}

Scene boardSessionScene(const Options& options) {
  BoardSessionSpec spec;
  Checkerboard& board = spec.board;
  board.cols = options.integer("cols", board.cols, 2, 100);
  board.rows = options.integer("rows", board.rows, 2, 100);
  board.square_mm = options.number("square", board.square_mm, 0.1, 1000);
  board.dark = options.number("dark", board.dark, 0, 1);
  board.light = options.number("light", board.light, 0, 1);
  spec.margin_mm = options.number("margin", spec.margin_mm, 0, 1000);
  spec.distance_mm = options.number("distance", spec.distance_mm, 50, 5000);
  spec.poses = options.integer("poses", spec.poses, 1, 1000);
  return sim::boardSessionScene(spec);
}

SolidPiece piece(std::variant<Box, Cylinder, Sphere> shape, const Eigen::Vector3d& at) {
  SolidPiece p{shape, Pose::identity(), {}};
  p.pose.translation = at;
  return p;
}

// A machined block, world z up, sitting on the table z = 0: a 120 x 80 x 20 base; a raised
// 70 x 80 step 15 mm higher with a 5 mm chamfer on its edge; a boss; a through hole, two blind
// holes (one narrow and deep, so its floor is shadowed) and a groove open at one end.
Solid machinedPart() {
  Solid part;
  part.add.push_back(piece(Box{{60, 40, 10}}, {0, 0, 10}));
  SolidPiece step = piece(Box{{35, 40, 10}}, {-25, 0, 25});
  // The chamfer keeps x + z <= 40 (the same in the step's frame, shifted by (-25, 0, 25)).
  step.clip.push_back({Eigen::Vector3d(1, 0, 1).normalized(), 40 / std::sqrt(2.0)});
  part.add.push_back(step);
  part.add.push_back(piece(Cylinder{10, 7}, {35, -12, 25}));
  part.cut.push_back(piece(Cylinder{6, 15}, {38, 20, 10}));
  part.cut.push_back(piece(Cylinder{8, 12}, {-35, 15, 35}));
  part.cut.push_back(piece(Cylinder{3, 15}, {-35, -20, 35}));
  part.cut.push_back(piece(Box{{24, 3, 5}}, {37.5, -33, 20}));
  return part;
}

Scene partScene(const Options& options) {
  const int n = options.integer("views", 8, 1, 360);
  const double elevation = options.number("elevation", 45, 5, 90) * kDegree;
  Scene scene;
  scene.objects.push_back({"table", Plane{250, 250}, Pose::identity(), 0.35});
  scene.objects.push_back({"part", machinedPart(), Pose::identity(), 0.7});
  const Eigen::Vector3d centre(0, 0, 15);
  const Eigen::Vector3d eye =
      centre + 400 * Eigen::Vector3d(0, -std::cos(elevation), std::sin(elevation));
  // At elevation 90 the camera looks straight down; world y is then its up direction.
  const Eigen::Vector3d up =
      elevation > 89 * kDegree ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  scene.views = turntable(lookAt(eye, centre, up), centre, Eigen::Vector3d::UnitZ(), n);
  return scene;
}

struct NamedScene {
  const char* name;
  std::vector<std::string> keys;
  Scene (*make)(const Options&);
};

const std::vector<NamedScene>& namedScenes() {
  static const std::vector<NamedScene> scenes = {
      {"plane", {"distance", "tilt", "size", "albedo", "views", "arc"}, planeScene},
      {"sphere-on-plane", {"albedo", "views", "arc"}, sphereOnPlaneScene},
      {"board",
       {"cols", "rows", "square", "margin", "distance", "tilt", "views", "arc"},
       boardScene},
      {"board-session",
       {"cols", "rows", "square", "dark", "light", "margin", "distance", "poses"},
       boardSessionScene},
      {"part", {"views", "elevation"}, partScene},
  };
  return scenes;
}

}  // namespace

std::vector<std::string> sceneNames() {
  std::vector<std::string> names;
  for (const NamedScene& scene : namedScenes()) names.push_back(scene.name);
  return names;
}

Scene namedScene(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  const std::string_view name = spec.substr(0, colon);
  for (const NamedScene& named : namedScenes()) {
    if (name != named.name) continue;
    const Options options(spec, colon == std::string_view::npos ? "" : spec.substr(colon + 1),
                          named.keys);
    Scene scene = named.make(options);
    scene.name = std::string(spec);
    return scene;
  }
  std::string valid;
  for (const std::string& n : sceneNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw Error("unknown scene \"" + std::string(name) + "\" (valid: " + valid + ")");
}

}  // namespace gridscan::sim
