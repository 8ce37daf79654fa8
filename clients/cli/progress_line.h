// A progress line for long offline work: on a terminal, one line on stderr redrawn in place
// ("  merge      [#########           ]  4/8"); elsewhere (a log, a test) nothing until the stage
// ends, so that logs hold one line a stage, not one a step.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <string>

namespace gridscan::cli {

class ProgressLine {
 public:
  explicit ProgressLine(std::string stage) : stage_(std::move(stage)), tty_(::isatty(2) == 1) {}
  ~ProgressLine() {
    if (drawn_) std::fputc('\n', stderr);
  }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void operator()(std::size_t done, std::size_t total) {
    if (!tty_ || total == 0) return;
    constexpr std::size_t kWidth = 30;
    const std::size_t filled = done * kWidth / total;
    std::fprintf(stderr, "\r  %-10s [%s%s] %zu/%zu", stage_.c_str(),
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, ' ').c_str(), done,
                 total);
    std::fflush(stderr);
    drawn_ = true;
  }

 private:
  std::string stage_;
  bool tty_;
  bool drawn_ = false;
};

}  // namespace gridscan::cli
