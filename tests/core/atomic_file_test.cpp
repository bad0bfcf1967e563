#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::core {
namespace {
namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndCreatesFolders) {
  smartway::testing::TempDir dir;
  writeFileAtomic(dir / "a/b/c.txt", "hello");
  EXPECT_EQ(readFile(dir / "a/b/c.txt"), "hello");
}

TEST(AtomicFile, FailedWriterLeavesOldFileAndNoTemporaries) {
  smartway::testing::TempDir dir;
  writeFileAtomic(dir / "x.txt", "old");
  EXPECT_THROW(writeAtomic(dir / "x.txt",
                           [](const fs::path& tmp) {
                             smartway::testing::writeText(tmp, "half");
                             throw std::runtime_error("disk full");
                           }),
               std::runtime_error);
  EXPECT_EQ(readFile(dir / "x.txt"), "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    ++files;
    (void)e;
  }
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, ReadMissingFileIsInputError) {
  EXPECT_THROW(readFile("/nonexistent/file"), InputError);
}

TEST(AtomicFile, ReadsAFolderAsInputError) {
  smartway::testing::TempDir dir;
  EXPECT_THROW(readFile(dir.path()), InputError);
}

TEST(AtomicFile, ReadsADeviceAsItComes) {
  EXPECT_EQ(readFile("/dev/null"), "");  // not a regular file: read as it comes
}

TEST(AtomicFile, StreamWritesTheChunksInOrder) {
  smartway::testing::TempDir dir;
  writeStreamAtomic(dir / "s.bin", 9, [](const ByteSink& sink) {
    sink("abc", 3);
    sink("", 0);
    sink("defghi", 6);
  });
  EXPECT_EQ(readFile(dir / "s.bin"), "abcdefghi");
}

TEST(AtomicFile, FailedStreamLeavesOldFileAndNoTemporaries) {
  smartway::testing::TempDir dir;
  writeFileAtomic(dir / "s.bin", "old");
  EXPECT_THROW(writeStreamAtomic(dir / "s.bin", 100,
                                 [](const ByteSink& sink) {
                                   sink("half", 4);
                                   throw std::runtime_error("tensor lost");
                                 }),
               EnvironmentError);
  EXPECT_EQ(readFile(dir / "s.bin"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace smartway::core
