// The folder source of `gridscan process`: the .gsp patches of one scan, a directory's or files
// given, read and checked, then handed to the chain in view order.
#pragma once

#include <filesystem>
#include <vector>

#include "clients/cli/view_chain.h"

namespace gridscan::cli {

// Reads the patches of `inputs` (directories, sorted by name, and files as given), refusing (or
// with `skip_bad` skipping, each reported) a file that does not read, and patches that are not
// one scan's views, each once, at poses that are not all the same; then adds them to `chain` in
// view order.
void readFolder(const std::vector<std::filesystem::path>& inputs, bool skip_bad, ViewChain& chain);

}  // namespace gridscan::cli
