// What the Open3D peers of the bench suites share; included only from their Open3D sources.
#pragma once

#include <Eigen/Core>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace gridscan::bench {

// Points of 3 floats each as Open3D takes them.
inline std::vector<Eigen::Vector3d> toEigen(const std::vector<float>& xyz) {
  std::vector<Eigen::Vector3d> out(xyz.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return out;
}

// The threads OpenMP starts by default: OMP_NUM_THREADS, else one per hardware thread.
inline int openmpThreads() {
  if (const char* env = std::getenv("OMP_NUM_THREADS")) return std::stoi(env);
  return int(std::thread::hardware_concurrency());
}

}  // namespace gridscan::bench
