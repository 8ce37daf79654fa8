// The solve of `gridscan calibrate solve`, which `calibrate capture --out` runs too at the end of a
// capture with enough good poses (calibrate_command.cpp).
#pragma once

#include <filesystem>

namespace gridscan::cli {

struct SolveOptions {
  std::filesystem::path session;
  std::filesystem::path out = "rig.json";
  double working_distance_mm = 0;  // 0: the median board distance
  bool quiet = false;              // no line per solver iteration
};

// Solves the board session, writes the rig file and, beside it, the text report and its images
// (<out>.report.txt, .residuals.png, .depth-sigma.png, .camera- and
// .projector-projection-sigma.png), printing a line per view and per solver iteration, then the
// report. gridscan::Error on a bad session or a failed solve.
void solveSession(const SolveOptions& options);

}  // namespace gridscan::cli
