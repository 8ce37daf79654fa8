#include "sim/scene/albedo.h"

#include <cmath>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan::sim {
namespace {

void requireReflectance(double value, const char* what, const char* field) {
  if (!(value >= 0 && value <= 1))
    throw Error(std::string(what) + ": " + field + " " + std::to_string(value) +
                " is outside 0..1");
}

}  // namespace

void validateAlbedo(const Albedo& albedo, const char* what) {
  if (const double* constant = std::get_if<double>(&albedo)) {
    requireReflectance(*constant, what, "albedo");
    return;
  }
  const auto& board = std::get<Checkerboard>(albedo);
  if (board.cols < 1 || board.rows < 1 || board.cols > 1000 || board.rows > 1000)
    throw Error(std::string(what) + ": checkerboard needs 1..1000 columns and rows of squares");
  if (!(board.square_mm > 0 && std::isfinite(board.square_mm)))
    throw Error(std::string(what) + ": checkerboard square size must be positive");
  requireReflectance(board.dark, what, "checkerboard dark albedo");
  requireReflectance(board.light, what, "checkerboard light albedo");
}

double albedoAt(const Albedo& albedo, const Eigen::Vector3d& local_point) {
  if (const double* constant = std::get_if<double>(&albedo)) return *constant;
  const auto& board = std::get<Checkerboard>(albedo);
  const double i = std::floor(local_point.x() / board.square_mm + 0.5 * board.cols);
  const double j = std::floor(local_point.y() / board.square_mm + 0.5 * board.rows);
  if (i < 0 || j < 0 || i >= board.cols || j >= board.rows) return board.light;
  return std::fmod(i + j, 2.0) == 0 ? board.dark : board.light;
}

}  // namespace gridscan::sim
