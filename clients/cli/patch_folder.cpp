#include "clients/cli/patch_folder.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <utility>

#include "clients/cli/decode_summary.h"
#include "clients/cli/merge_stages.h"
#include "clients/cli/progress_line.h"
#include "pipeline/core/error.h"
#include "pipeline/io/gsp_file.h"

namespace gridscan::cli {
namespace {

namespace fs = std::filesystem;

// The .gsp files of the inputs: a directory's, sorted by name, and files as given.
std::vector<fs::path> patchFiles(const std::vector<fs::path>& inputs) {
  std::vector<fs::path> files;
  for (const fs::path& input : inputs) {
    if (!fs::is_directory(input)) {
      if (!fs::exists(input)) throw Error(input.string() + ": no such file or directory");
      files.push_back(input);
      continue;
    }
    std::vector<fs::path> found;
    for (const fs::directory_entry& entry : fs::directory_iterator(input))
      if (entry.is_regular_file() && entry.path().extension() == ".gsp")
        found.push_back(entry.path());
    if (found.empty()) throw Error(input.string() + ": no .gsp patches in it");
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

struct LoadedPatch {
  fs::path file;
  DepthPatch patch;
};

// Reads the patches, refusing (or with --skip-bad skipping, each reported) a file that does not
// read; then checks that they are one scan's views, each once, at poses that are not all the same.
std::vector<LoadedPatch> loadScan(const std::vector<fs::path>& files, bool skip_bad) {
  std::vector<LoadedPatch> loaded;
  ProgressLine progress("read");
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      loaded.push_back({files[i], readPatchFile(files[i])});
    } catch (const Error& e) {
      if (!skip_bad) throw;
      std::printf("  skipped      %s\n", e.what());
    }
    progress(i + 1, files.size());
  }
  if (loaded.empty()) throw Error("no patch could be read");
  std::sort(loaded.begin(), loaded.end(), [](const LoadedPatch& a, const LoadedPatch& b) {
    return a.patch.metadata().view < b.patch.metadata().view;
  });
  const LoadedPatch& first = loaded.front();
  for (std::size_t i = 1; i < loaded.size(); ++i) {
    const LoadedPatch& p = loaded[i];
    if (p.patch.metadata().scan_id != first.patch.metadata().scan_id)
      throw Error(p.file.string() + " is of scan " + std::to_string(p.patch.metadata().scan_id) +
                  ", " + first.file.string() + " of scan " +
                  std::to_string(first.patch.metadata().scan_id) +
                  ": process one scan's patches at a time");
    if (p.patch.metadata().view == loaded[i - 1].patch.metadata().view)
      throw Error(p.file.string() + " and " + loaded[i - 1].file.string() + " are both view " +
                  std::to_string(p.patch.metadata().view));
  }
  if (loaded.size() > 1) {
    bool all_same = true;
    for (const LoadedPatch& p : loaded)
      all_same = all_same && p.patch.pose().matrix() == first.patch.pose().matrix();
    if (all_same)
      throw Error("the " + std::to_string(loaded.size()) +
                  " patches all have the same pose: they carry no pose guesses (a scan with a "
                  "stage gives each view its own), so they cannot be placed");
  }
  return loaded;
}

}  // namespace

void readFolder(const std::vector<fs::path>& inputs, bool skip_bad, ViewChain& chain) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<LoadedPatch> loaded = loadScan(patchFiles(inputs), skip_bad);
  std::size_t points = 0;
  for (const LoadedPatch& p : loaded) points += p.patch.validCount();
  std::printf("gridscan process: %zu views of scan %llu (%.2f million points)\n", loaded.size(),
              static_cast<unsigned long long>(loaded.front().patch.metadata().scan_id),
              millions(points));
  std::printf("  read         %zu patches in %.1f s\n", loaded.size(), secondsSince(start));
  ProgressLine progress("align");
  for (std::size_t k = 0; k < loaded.size(); ++k) {
    chain.add(std::move(loaded[k].patch));
    progress(k + 1, loaded.size());
  }
}

}  // namespace gridscan::cli
