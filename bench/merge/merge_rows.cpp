#include "bench/merge/merge_rows.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/merge/merge_methods.h"
#include "bench/merge/merge_views.h"

namespace gridscan::bench {
namespace {

namespace fs = std::filesystem;

// A directory of its own under the temporary directory, removed with everything in it.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("gridscan-bench-merge-" + std::to_string(getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

using Results = std::map<std::string, std::string>;

// Runs one method in a new process of `self`, its output in DIR/<method>.log.
Results runChild(const char* self, const char* flag, const std::string& method,
                 const fs::path& dir) {
  const std::string out = (dir / (method + ".txt")).string(),
                    log = (dir / (method + ".log")).string(), dir_text = dir.string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> args = {self, flag, method, dir_text, out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, self, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0)
    throw std::runtime_error(std::string("cannot start ") + self + ": " + std::strerror(error));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("waitpid: " + std::string(std::strerror(errno)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream file(log);
    const std::string text((std::istreambuf_iterator<char>(file)), {});
    throw std::runtime_error("merge method " + method + " failed (status " +
                             std::to_string(status) + "): " + text);
  }
  return readMethodResults(out);
}

double number(const Results& r, const std::string& key) {
  const auto it = r.find(key);
  if (it == r.end()) throw std::runtime_error("merge method results have no " + key);
  return std::stod(it->second);
}

double peakMb(const Results& r) {
  return number(r, "peak_rss_kb") / 1024;
}

// The text of one method's run, for a row's notes.
std::string describe(const char* who, const Results& r) {
  return format(
      "%s: %.0f ms, peak RSS %.0f MB (%.0f MB resident with the input loaded, %.0f MB beyond "
      "it), %.0f vertices, %.0f triangles, Chamfer %.1f um (mesh to truth %.1f, truth to mesh "
      "%.1f), Hausdorff %.0f um (mesh to truth %.0f, truth to mesh %.0f); %s",
      who, number(r, "ms"), peakMb(r), number(r, "input_rss_kb") / 1024,
      peakMb(r) - number(r, "input_rss_kb") / 1024, number(r, "vertices"), number(r, "triangles"),
      number(r, "chamfer_um"), number(r, "to_truth_mean_um"), number(r, "from_truth_mean_um"),
      number(r, "hausdorff_um"), number(r, "to_truth_max_um"), number(r, "from_truth_max_um"),
      r.at("notes").c_str());
}

}  // namespace

void addMergeRows(Report& report, const char* self, const char* hidden_flag) {
  const ScratchDir dir;
  writeMergeViews(dir.path);
  const std::size_t truth_samples = truthSamples(dir.path).size() / 3;
  const std::vector<MergeMethod>& methods = mergeMethods();
  std::vector<Results> results;
  for (const MergeMethod& m : methods) {
    std::printf("merge: running %s\n", m.name.c_str());
    std::fflush(stdout);
    results.push_back(runChild(self, hidden_flag, m.name, dir.path));
  }
  const Results& ours = results.front();
  const std::string input = format(
      "part, %d views at their true poses, default rig without lens distortion, true depth + "
      "%.3f mm Gaussian noise along each ray; each method in its own process, timed once from "
      "its input in its own types to its mesh (ours includes writing the PLY, the peers do not "
      "write), peak RSS = the process's ru_maxrss then (with its input; the part beyond the "
      "input in the notes)",
      kMergeViews, kMergeSigma);
  const std::string metric = format(
      "Chamfer = mean of (area-weighted mean distance of the mesh's vertices to the truth "
      "surface: the nearer of the scene along the vertex normal within 1 mm and the nearest "
      "truth sample) and (mean exact point-to-triangle distance of %zu truth samples, every 2nd "
      "pixel of every 2nd row of the 8 views' noise-free depth, to the mesh); Hausdorff = the "
      "larger maximum of the two directions",
      truth_samples);
  report.add({"merge_ours", number(ours, "ms"), "ms", "", std::nullopt,
              describe("ours", ours) + "; " + input + "; " + metric});
  std::size_t fastest = 1, leanest = 1, closest = 1;
  for (std::size_t k = 1; k < methods.size(); ++k) {
    const Results& r = results[k];
    const std::string& name = methods[k].name;
    const std::string& peer = methods[k].peer;
    report.add({"merge_time_vs_" + name, number(ours, "ms"), "ms", peer, number(r, "ms"),
                describe(peer.c_str(), r)});
    report.add({"merge_peak_rss_vs_" + name, peakMb(ours), "MB", peer, peakMb(r),
                format("beyond the input: ours %.0f MB, the peer %.0f MB",
                       peakMb(ours) - number(ours, "input_rss_kb") / 1024,
                       peakMb(r) - number(r, "input_rss_kb") / 1024)});
    report.add({"merge_chamfer_vs_" + name, number(ours, "chamfer_um"), "um", peer,
                number(r, "chamfer_um"), ""});
    report.add({"merge_hausdorff_vs_" + name, number(ours, "hausdorff_um"), "um", peer,
                number(r, "hausdorff_um"), ""});
    report.add({"merge_triangles_vs_" + name, number(ours, "triangles"), "triangles", peer,
                number(r, "triangles"), ""});
    if (number(r, "ms") < number(results[fastest], "ms")) fastest = k;
    if (peakMb(r) < peakMb(results[leanest])) leanest = k;
    if (number(r, "chamfer_um") < number(results[closest], "chamfer_um")) closest = k;
  }
  // The goal: more accurate than both peers, in less time, with far less memory (a factor 4 is
  // what "far" is taken to mean here).
  const bool met = number(ours, "chamfer_um") < number(results[closest], "chamfer_um") &&
                   number(ours, "ms") < number(results[fastest], "ms") &&
                   4 * peakMb(ours) <= peakMb(results[leanest]);
  report.add({"merge_goal_chamfer_vs_best_peer", number(ours, "chamfer_um"), "um",
              methods[closest].peer, number(results[closest], "chamfer_um"),
              format("goal (a lower Chamfer than the most accurate peer, less time than the "
                     "fastest, %s, %.0f ms against our %.0f, and a quarter of the peak RSS of the "
                     "leanest, %s, %.0f MB against our %.0f): %s",
                     methods[fastest].peer.c_str(), number(results[fastest], "ms"),
                     number(ours, "ms"), methods[leanest].peer.c_str(), peakMb(results[leanest]),
                     peakMb(ours), goal(met).c_str())});
  report.add({"merge_goal_time_vs_fastest_peer", number(ours, "ms"), "ms", methods[fastest].peer,
              number(results[fastest], "ms"), ""});
  report.add({"merge_goal_peak_rss_vs_leanest_peer", peakMb(ours), "MB", methods[leanest].peer,
              peakMb(results[leanest]), "the goal asks for a ratio of 4 or more"});
}

}  // namespace gridscan::bench
