// The benchmark report format of DESIGN.md: build/bench/<suite>.json holds
// {"suite", "machine", "results": [{"name", "value", "unit", "peer", "peer_value", "ratio",
// "notes"}]} where ratio = peer_value / value (for times and sizes, above 1 means gridscan does
// better).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gridscan::bench {

struct Result {
  std::string name;
  double value = 0;
  std::string unit;
  std::string peer;  // another library, the paper, or a physical floor; empty when none
  std::optional<double> peer_value;
  std::string notes;
};

class Report {
 public:
  explicit Report(std::string suite) : suite_(std::move(suite)) {}
  void add(Result result) { results_.push_back(std::move(result)); }
  // Writes the JSON (creating the directory) and prints a table to stdout.
  void write(const std::filesystem::path& path) const;

 private:
  std::string suite_;
  std::vector<Result> results_;
};

// CPU model, core count and kernel, for the report's "machine" field.
std::string machineDescription();

// snprintf into a string (up to 4095 characters); checked by -Wformat like printf.
__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...);

// The values, each printed with `fmt`, separated by spaces (the runs behind a result, for notes).
std::string listed(const std::vector<double>& values, const char* fmt = "%.3f");

// A goal's verdict for a result's notes: "met" or "NOT met".
std::string goal(bool met);

// A suite's main: `<name> OUT.json` runs `run` with the path; a wrong command line exits 2, and
// any exception is one line on stderr naming the suite, and exit 1 (never a report of zeros).
int suiteMain(int argc, char** argv, const char* name, int (*run)(const char* out_path));

}  // namespace gridscan::bench
