// Where a test finds its scratch space and the programs it runs. The paths depend on the build
// directory, so they are compiled into test_environment.cpp alone: every other test source is
// then the same in each preset's build, and the compiler cache serves it.
#pragma once

#include <filesystem>
#include <string>

namespace gridscan::testing {

// The build's scratch directory for tests (build/<preset>/tests/tmp); may not exist yet.
std::filesystem::path tmpDir();
// The programs under test; empty where this configuration does not build them.
std::string simcamExecutable();
std::string cliExecutable();
std::string daemonExecutable();
// Aravis's own arv-camera-test-0.8; empty when it is not installed.
std::string arvCameraTestExecutable();
// Aravis's own arv-fake-gv-camera-0.8; empty when it is not installed.
std::string arvFakeGvCameraExecutable();

}  // namespace gridscan::testing
