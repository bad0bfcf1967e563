#include "model/torch_archive.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "model/weights.h"
#include "testing/support.h"

namespace smartway::model {
namespace {
namespace fs = std::filesystem;

std::string messageOf(std::string_view bytes) {
  try {
    checkTorchArchive(bytes, "w.pt");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

// A real archive written by LibTorch, and one written by Python's torch.save (a fuzz seed; its
// first byte is the harness's parser selector).
std::string libtorchArchive(const fs::path& dir) {
  writeTensorDict(dir / "w.pt", {{"fc.weight", torch::randn({2, 3})}, {"fc.bias", torch::zeros({2})}});
  return core::readFile(dir / "w.pt");
}
std::string corpusFile(const std::string& name) {
  return core::readFile(smartway::testing::projectRoot() / "tests/fuzz/corpus/checkpoint" / name).substr(1);
}

TEST(TorchArchive, ArchivesFromLibTorchAndPythonPass) {
  smartway::testing::TempDir dir;
  EXPECT_EQ(messageOf(libtorchArchive(dir.path())), "");
  EXPECT_EQ(messageOf(corpusFile("python_tensor_dict.pt")), "");
}

TEST(TorchArchive, AStringLongerThanTheFileIsRefusedBeforeLibTorchAllocatesIt) {
  // Found by the checkpoint fuzzer: a BINUNICODE claiming 1.3 GB in a 1 KiB file, which
  // LibTorch's unpickler would zero-fill before noticing.
  const std::string hostile = corpusFile("torch_pickle_1gib_string");
  EXPECT_NE(messageOf(hostile).find("claims 1308622851 bytes"), std::string::npos) << messageOf(hostile);
  EXPECT_THROW(parseTensorDict(hostile, "w.pt"), core::InputError);
  // And one whose LONG_BINPUT memo index would make LibTorch resize its memo table to 26 GB.
  const std::string memo = corpusFile("torch_pickle_26gb_memo");
  EXPECT_NE(messageOf(memo).find("memo index 1661166452"), std::string::npos) << messageOf(memo);
}

TEST(TorchArchive, CompressedTruncatedAndForeignFilesAreRefused) {
  smartway::testing::TempDir dir;
  const std::string good = libtorchArchive(dir.path());
  EXPECT_NE(messageOf("hello").find("not a torch.save zip archive"), std::string::npos);
  EXPECT_NE(messageOf(good.substr(0, good.size() / 2)).find("truncated"), std::string::npos);
  // The first central-directory entry marked deflated (method 8).
  std::string deflated = good;
  const size_t cd = deflated.find("PK\x01\x02");
  ASSERT_NE(cd, std::string::npos);
  deflated[cd + 10] = 8;
  EXPECT_NE(messageOf(deflated).find("compressed"), std::string::npos) << messageOf(deflated);
  // An entry whose size runs past the file.
  std::string oversized = good;
  oversized[cd + 24 + 3] = oversized[cd + 20 + 3] = '\x7f';
  EXPECT_NE(messageOf(oversized).find("more than the file holds"), std::string::npos) << messageOf(oversized);
}

}  // namespace
}  // namespace smartway::model
