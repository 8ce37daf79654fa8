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

}  // namespace gridscan::bench
