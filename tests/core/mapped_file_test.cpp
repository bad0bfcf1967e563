#include "core/mapped_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::core {
namespace {

TEST(MappedFile, MapsAFilesBytes) {
  smartway::testing::TempDir dir;
  std::string text(100000, 'x');
  for (size_t i = 0; i < text.size(); ++i) text[i] = static_cast<char>('a' + i % 26);
  smartway::testing::writeText(dir / "f.bin", text);
  const MappedFile file(dir / "f.bin");
  EXPECT_TRUE(file.mapped());
  EXPECT_EQ(file.bytes(), text);
  file.release(10, 90000);  // dropped pages read back from the file
  EXPECT_EQ(file.bytes(), text);
  file.release(99990, 1000);  // past the end: clipped
  EXPECT_EQ(file.bytes().substr(99990), text.substr(99990));
}

// Released pages leave the process's memory: what a 64 MB checkpoint's bytes no longer cost
// once its tensors are copied out.
TEST(MappedFile, ReleasedPagesLeaveTheProcesssMemory) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's shadow memory changes what is resident";
#endif
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "big.bin", std::string(64u << 20, 'z'));
  const MappedFile file(dir / "big.bin");
  ASSERT_TRUE(file.mapped());
  const long before = smartway::testing::residentKb();
  long sum = 0;
  for (size_t i = 0; i < file.bytes().size(); i += 4096) sum += file.bytes()[i];
  EXPECT_EQ(sum, long{'z'} * (64 << 20) / 4096);
  const long touched = smartway::testing::residentKb();
  file.release(0, file.bytes().size());
  const long released = smartway::testing::residentKb();
  EXPECT_GT(touched, before + 48 * 1024) << before << " / " << touched << " kB";
  EXPECT_LT(released, touched - 48 * 1024) << touched << " / " << released << " kB";
}

TEST(MappedFile, EmptyFilesAndPipesAreReadMissingOnesAndFoldersRefused) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "empty", "");
  const MappedFile empty(dir / "empty");
  EXPECT_FALSE(empty.mapped());
  EXPECT_TRUE(empty.bytes().empty());
  const MappedFile device("/dev/null");
  EXPECT_FALSE(device.mapped());
  EXPECT_TRUE(device.bytes().empty());
  EXPECT_THROW(MappedFile(dir / "missing"), InputError);
  EXPECT_THROW(MappedFile(dir.path()), InputError);
}

}  // namespace
}  // namespace smartway::core
