// The decoder's SIMD targets (DecodeOptions::target, GRIDSCAN_DECODE_TARGET): which this build has,
// and the errors for a name it does not have or this CPU does not run. DecodeKernel runs each
// target this CPU runs against the row passes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/decode/fringe_decoder.h"
#include "sim/rig_spec.h"

namespace gridscan {
namespace {

bool has(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

// The message of the gridscan::Error that making a decoder with `options` throws.
std::string errorOf(const DecodeOptions& options) {
  const sim::RigSpec rig;
  try {
    FringeDecoder(rig.model(), PatternSequence(PatternSpec{}), options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DecodeTargets, TheBuildHasEveryTargetOfItsArchitecture) {
  const std::vector<std::string> built = decodeTargets();
#if defined(__x86_64__)
  EXPECT_EQ(built, (std::vector<std::string>{"avx3", "avx2", "sse4", "scalar"}));
#elif defined(__aarch64__)
  EXPECT_EQ(built, (std::vector<std::string>{"neon", "scalar"}));
#endif
  for (const std::string& target : runnableDecodeTargets()) EXPECT_TRUE(has(built, target));
  EXPECT_TRUE(has(runnableDecodeTargets(), "scalar"));
}

TEST(DecodeTargets, TheDefaultIsTheBestThisCpuRuns) {
  const sim::RigSpec rig;
  const FringeDecoder decoder(rig.model(), PatternSequence(PatternSpec{}));
  EXPECT_EQ(decoder.target(), runnableDecodeTargets().front());
}

TEST(DecodeTargets, AnUnknownTargetIsAnErrorNamingItAndTheBuildsTargets) {
  const std::string e = errorOf({.target = "avx9"});
  EXPECT_NE(e.find("\"avx9\""), std::string::npos) << e;
  EXPECT_NE(e.find("decode options: target"), std::string::npos) << e;
  EXPECT_NE(e.find("scalar"), std::string::npos) << e;
}

TEST(DecodeTargets, ATargetThisCpuDoesNotRunIsAnErrorNamingWhatItRuns) {
  const std::vector<std::string> runnable = runnableDecodeTargets();
  for (const std::string& target : decodeTargets()) {
    if (has(runnable, target)) continue;
    const std::string e = errorOf({.target = target});
    EXPECT_NE(e.find("\"" + target + "\""), std::string::npos) << e;
    EXPECT_NE(e.find("not one this CPU runs"), std::string::npos) << e;
  }
}

TEST(DecodeTargets, TheEnvironmentVariableChoosesWhenTheOptionIsEmpty) {
  const sim::RigSpec rig;
  ASSERT_EQ(setenv("GRIDSCAN_DECODE_TARGET", "scalar", 1), 0);
  const std::string chosen = FringeDecoder(rig.model(), PatternSequence(PatternSpec{})).target();
  const std::string overridden = FringeDecoder(rig.model(), PatternSequence(PatternSpec{}),
                                               {.target = runnableDecodeTargets().front()})
                                     .target();
  ASSERT_EQ(setenv("GRIDSCAN_DECODE_TARGET", "sse9", 1), 0);
  const std::string e = errorOf({});
  ASSERT_EQ(unsetenv("GRIDSCAN_DECODE_TARGET"), 0);
  EXPECT_EQ(chosen, "scalar");
  EXPECT_EQ(overridden, runnableDecodeTargets().front());
  EXPECT_NE(e.find("\"sse9\" (GRIDSCAN_DECODE_TARGET)"), std::string::npos) << e;
}

}  // namespace
}  // namespace gridscan
