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

}  // namespace
}  // namespace smartway::core
