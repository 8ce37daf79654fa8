// Running the `gridscan` program under test, as a user's shell would, with its stdout and stderr
// captured apart.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gridscan::testing {

struct RunResult {
  int status = -1;  // exit code, or 128 + signal
  std::string out;
  std::string err;
};

// Runs the gridscan binary with `args`; its output is kept in `log_dir` (stdout, stderr). A run
// that outlives a generous limit is killed (a hang fails the test rather than blocking it).
RunResult runGridscan(const std::vector<std::string>& args, const std::filesystem::path& log_dir);

// The first line of `text` that starts with `start` (a table's row), without its newline; empty if
// none does.
std::string lineStartingWith(const std::string& text, const std::string& start);

// "aravis, sim, v4l2" as {"aravis", "sim", "v4l2"}, as `gridscan devices` joins names.
std::vector<std::string> splitList(const std::string& text);

// The whole of a text file.
std::string slurp(const std::filesystem::path& path);

}  // namespace gridscan::testing
