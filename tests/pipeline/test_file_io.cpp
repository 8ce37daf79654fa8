// The atomic writer: a write that fails at any step leaves the target as it was and no temporary
// file behind; staged files and streams appear only on commit. Reading whole files with a size
// limit.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <unistd.h>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using testing::errorOf;

class FileIo : public ::testing::Test {
 protected:
  void SetUp() override { dir = testing::freshTestDir(); }

  std::vector<std::string> names() const { return testing::filesIn(dir); }

  fs::path dir;
};

TEST_F(FileIo, WritesAndReplacesWholeFiles) {
  writeFileAtomically(dir / "a.txt", "first");
  EXPECT_EQ(readFile(dir / "a.txt"), "first");
  const std::vector<std::uint8_t> bytes{0, 1, 2, 255};
  writeFileAtomically(dir / "a.txt", bytes);
  EXPECT_EQ(readFile(dir / "a.txt"), std::string("\0\1\2\xff", 4));
  const std::string head = "head ", tail = "tail";
  const std::span<const std::uint8_t> parts[] = {asBytes(head), {}, asBytes(tail)};
  writeFileAtomically(dir / "a.txt", parts);
  EXPECT_EQ(readFile(dir / "a.txt"), "head tail");
  writeFileAtomically(dir / "empty", "");
  EXPECT_EQ(readFile(dir / "empty"), "");
  EXPECT_EQ(names(), (std::vector<std::string>{"a.txt", "empty"}));
}

TEST_F(FileIo, AWriteThatFailsMidwayLeavesTheTargetAndNoTemporaryFile) {
  writeFileAtomically(dir / "target", "old contents");
  // The file size limit makes write() fail with EFBIG part way through the data (SIGXFSZ
  // ignored, else it would end the process). The limit is restored before anything is checked.
  const std::string big(1 << 20, 'x');
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 64 << 10;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string message = errorOf([&] { writeFileAtomically(dir / "target", big); });
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);

  EXPECT_EQ(message.rfind((dir / "target").string() + ": cannot write: ", 0), 0u) << message;
  EXPECT_EQ(readFile(dir / "target"), "old contents");
  EXPECT_EQ(names(), std::vector<std::string>{"target"});
}

TEST_F(FileIo, AFailedRenameOrCreateLeavesNothing) {
  // A non-empty directory cannot be replaced by a file.
  fs::create_directories(dir / "taken" / "inside");
  EXPECT_CONTAINS(errorOf([&] { writeFileAtomically(dir / "taken", "x"); }),
                  (dir / "taken").string() + ": cannot replace: ");
  EXPECT_TRUE(fs::is_directory(dir / "taken" / "inside"));
  EXPECT_EQ(names(), std::vector<std::string>{"taken"});
  EXPECT_CONTAINS(errorOf([&] { writeFileAtomically(dir / "missing" / "a", "x"); }),
                  (dir / "missing" / "a").string() + ": cannot create a temporary file beside it");
}

TEST_F(FileIo, StagedFilesAppearOnlyOnCommit) {
  writeFileAtomically(dir / "a", "old a");
  {
    StagedFile a(dir / "a", "new a");
    StagedFile b(dir / "b", "new b");
    // Hidden names beside the targets, one per call, though both staged by this process.
    const std::vector<std::string> staged = names();
    ASSERT_EQ(staged.size(), 3u);
    const std::string prefix_a = ".a.tmp-" + std::to_string(::getpid()) + "-";
    const std::string prefix_b = ".b.tmp-" + std::to_string(::getpid()) + "-";
    EXPECT_EQ(staged[0].rfind(prefix_a, 0), 0u) << staged[0];
    EXPECT_EQ(staged[1].rfind(prefix_b, 0), 0u) << staged[1];
    EXPECT_EQ(readFile(dir / staged[0]), "new a");
    EXPECT_EQ(readFile(dir / "a"), "old a");
    a.commit();
    b.commit();
  }
  EXPECT_EQ(readFile(dir / "a"), "new a");
  EXPECT_EQ(readFile(dir / "b"), "new b");
  EXPECT_EQ(names(), (std::vector<std::string>{"a", "b"}));

  // Never committed (as when an exception passes): removed, the target untouched.
  {
    StagedFile a(dir / "a", "abandoned");
    StagedFile again(dir / "a", "abandoned too");
    EXPECT_EQ(names().size(), 4u);
  }
  EXPECT_EQ(readFile(dir / "a"), "new a");
  EXPECT_EQ(names(), (std::vector<std::string>{"a", "b"}));
}

TEST_F(FileIo, AStreamIsWrittenPieceByPieceAndAppearsOnCommit) {
  writeFileAtomically(dir / "mesh", "old");
  std::string expected;
  {
    StagedStream stream(dir / "mesh");
    // Small pieces through the buffer and a large one past it, more than the buffer in all.
    for (int i = 0; i < 100000; ++i) {
      const std::string piece = std::to_string(i) + ",";
      stream.write(piece);
      expected += piece;
    }
    const std::string large(3u << 20, 'x');
    stream.write(large);
    expected += large;
    stream.write("end");
    expected += "end";
    EXPECT_EQ(readFile(dir / "mesh"), "old");
    stream.commit();
    EXPECT_THROW(stream.write("late"), Error);
  }
  EXPECT_EQ(readFile(dir / "mesh"), expected);
  EXPECT_EQ(names(), (std::vector<std::string>{"mesh"}));
  {
    StagedStream abandoned(dir / "mesh");
    abandoned.write("half a mesh");
  }
  EXPECT_EQ(readFile(dir / "mesh"), expected);
  EXPECT_EQ(names(), (std::vector<std::string>{"mesh"}));
}

TEST_F(FileIo, StagingDirectoriesAreNewAndHidden) {
  const fs::path one = makeStagingDirectory(dir / "set");
  const fs::path two = makeStagingDirectory(dir / "set");
  EXPECT_NE(one, two);
  EXPECT_EQ(one.parent_path(), dir);
  EXPECT_EQ(one.filename().string().rfind(".set.tmp-", 0), 0u) << one;
  EXPECT_TRUE(fs::is_directory(one) && fs::is_empty(one));
  EXPECT_CONTAINS(errorOf([&] { makeStagingDirectory(dir / "missing" / "set"); }),
                  "cannot create a temporary directory beside it");
}

TEST_F(FileIo, ReadFileRefusesWhatItCannotRead) {
  writeFileAtomically(dir / "ten", "0123456789");
  EXPECT_EQ(readFile(dir / "ten", 10, "a test file"), "0123456789");
  EXPECT_EQ(errorOf([&] { readFile(dir / "ten", 9, "a test file"); }),
            (dir / "ten").string() + ": 10 bytes, more than the 9 a test file may have");
  EXPECT_CONTAINS(errorOf([&] { readFile(dir / "none"); }),
                  (dir / "none").string() + ": cannot open: ");
  EXPECT_CONTAINS(errorOf([&] { readFile(dir); }), "is a directory, expected a file");
}

}  // namespace
}  // namespace gridscan
