#include "bench/report.h"

#include <sys/utsname.h>

#include <cstdarg>
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

namespace gridscan::bench {

std::string machineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  utsname un{};
  uname(&un);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, Linux " +
         un.release;
}

std::string format(const char* fmt, ...) {
  char buffer[4096];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  return buffer;
}

std::string listed(const std::vector<double>& values, const char* fmt) {
  std::string s;
  for (double v : values) {
    char one[64];
    std::snprintf(one, sizeof one, fmt, v);
    s += (s.empty() ? "" : " ") + std::string(one);
  }
  return s;
}

std::string goal(bool met) {
  return met ? "met" : "NOT met";
}

int suiteMain(int argc, char** argv, const char* name, int (*run)(const char* out_path)) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.json\n", name);
    return 2;
  }
  try {
    return run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

void Report::write(const std::filesystem::path& path) const {
  nlohmann::json results = nlohmann::json::array();
  std::printf("%-46s %12s %-10s %12s  %-24s %s\n", "name", "value", "unit", "peer_value", "peer",
              "ratio");
  for (const Result& r : results_) {
    nlohmann::json j = {{"name", r.name},  {"value", r.value}, {"unit", r.unit},
                        {"peer", r.peer},  {"notes", r.notes}, {"peer_value", nullptr},
                        {"ratio", nullptr}};
    std::string ratio = "-";
    if (r.peer_value) {
      j["peer_value"] = *r.peer_value;
      if (r.value != 0) {
        j["ratio"] = *r.peer_value / r.value;
        ratio = std::to_string(*r.peer_value / r.value);
      }
    }
    results.push_back(j);
    std::printf("%-46s %12.4g %-10s %12s  %-24s %s\n", r.name.c_str(), r.value, r.unit.c_str(),
                r.peer_value ? std::to_string(*r.peer_value).c_str() : "-", r.peer.c_str(),
                ratio.c_str());
  }
  const nlohmann::json doc = {
      {"suite", suite_}, {"machine", machineDescription()}, {"results", results}};
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  out << doc.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + path.string());
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace gridscan::bench
