#include "model/torch_archive.h"

#include <gtest/gtest.h>
#include <torch/torch.h>
#include <zlib.h>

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
  writeTensorDict(dir / "w.pt",
                  {{"fc.weight", torch::randn({2, 3})}, {"fc.bias", torch::zeros({2})}});
  return core::readFile(dir / "w.pt");
}
using smartway::testing::checkpointFuzzInput;
// A fuzzer's input the archive check refuses for `why`, and so the weights reader too.
void expectRefused(const std::string& corpus_name, const std::string& why) {
  const std::string input = checkpointFuzzInput(corpus_name);
  EXPECT_NE(messageOf(input).find(why), std::string::npos)
      << corpus_name << ": " << messageOf(input);
  EXPECT_THROW(parseTensorDict(input, "w.pt"), core::InputError) << corpus_name;
}

// The central-directory entry of the record whose name ends with `suffix`, and where its bytes are.
struct Entry {
  size_t directory = 0, name = 0, name_size = 0, start = 0,
         size = 0;  // offsets and lengths in bytes
};
Entry entryOf(const std::string& zip, const std::string& suffix) {
  const auto u16 = [&](size_t i) {
    return size_t(uint8_t(zip[i])) | size_t(uint8_t(zip[i + 1])) << 8;
  };
  const auto u32 = [&](size_t i) { return u16(i) | u16(i + 2) << 16; };
  for (size_t at = zip.find("PK\x01\x02"); at != std::string::npos;
       at = zip.find("PK\x01\x02", at + 4)) {
    const std::string name = zip.substr(at + 46, u16(at + 28));
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const size_t local = u32(at + 42);
      return {at, at + 46, name.size(), local + 30 + u16(local + 26) + u16(local + 28),
              u32(at + 24)};
    }
  }
  ADD_FAILURE() << "no entry ending in " << suffix;
  return {};
}
void fixCrc(std::string& zip, const Entry& e) {
  const uLong crc =
      crc32(0L, reinterpret_cast<const Bytef*>(zip.data() + e.start), static_cast<uInt>(e.size));
  for (int i = 0; i < 4; ++i)
    zip[e.directory + 16 + i] = static_cast<char>((crc >> (8 * i)) & 0xff);
}

TEST(TorchArchive, ArchivesFromLibTorchAndPythonPass) {
  smartway::testing::TempDir dir;
  EXPECT_EQ(messageOf(libtorchArchive(dir.path())), "");
  EXPECT_EQ(messageOf(checkpointFuzzInput("python_tensor_dict.pt")), "");
}

TEST(TorchArchive, AStringLongerThanTheFileIsRefusedBeforeLibTorchAllocatesIt) {
  // Found by the checkpoint fuzzer: a BINUNICODE claiming 1.3 GB in a 1 KiB file, which
  // LibTorch's unpickler would zero-fill before noticing.
  expectRefused("torch_pickle_1gib_string", "claims 1308622851 bytes");
  // And one whose LONG_BINPUT memo index would make LibTorch resize its memo table to 26 GB.
  expectRefused("torch_pickle_26gb_memo", "memo index 1661166452");
  // The pickle named "data.pkL": LibTorch finds it ignoring case, so the walk must too.
  expectRefused("torch_pickle_name_case", "data.pkL, pickle byte");
}

// LibTorch's unpickler trusts the stack: the fuzzer's pickle ending in TUPLE2 over one value
// made it free a wild pointer. The walk keeps pickletools' stack discipline instead.
TEST(TorchArchive, APickleThatPopsWhatIsNotThereIsRefused) {
  expectRefused("torch_pickle_short_stack", "pops 2 items, the stack holds 1");
  // {"a": <missing>}: LibTorch's SETITEMS read the missing value from past its stack's end.
  expectRefused("torch_pickle_odd_setitems", "a dict built from 1 items");
  smartway::testing::TempDir dir;
  const std::string good = libtorchArchive(dir.path());
  const Entry pickle = entryOf(good, "data.pkl");
  ASSERT_EQ(good[pickle.start + pickle.size - 1], '.');
  std::string cases[] = {good, good, good};
  cases[0][pickle.start + pickle.size - 1] = ')';  // STOP replaced: a second value, and no STOP
  ASSERT_EQ(good[pickle.start + pickle.size - 3], 'q');  // the last BINPUT, before STOP
  cases[1][pickle.start + pickle.size - 3] = 'h';        // now a BINGET of the slot it was to write
  cases[2][pickle.start + 2] = 'e';                      // APPENDS with no mark
  const char* expected[] = {"ends without STOP", "memo slot", "needs a mark"};
  for (int k = 0; k < 3; ++k)
    EXPECT_NE(messageOf(cases[k]).find(expected[k]), std::string::npos)
        << k << ": " << messageOf(cases[k]);
}

TEST(TorchArchive, CompressedTruncatedAndForeignFilesAreRefused) {
  smartway::testing::TempDir dir;
  const std::string good = libtorchArchive(dir.path());
  EXPECT_NE(messageOf("hello").find("not a torch.save zip archive"), std::string::npos);
  EXPECT_NE(messageOf(good.substr(0, good.size() / 2)).find("truncated"), std::string::npos);
  // The pickle marked deflated (method 8): it must be stored for the walk below.
  std::string deflated = good;
  deflated[entryOf(good, "data.pkl").directory + 10] = 8;
  EXPECT_NE(messageOf(deflated).find("compressed"), std::string::npos) << messageOf(deflated);
  // A tensor record may be deflated (TorchScript deflates its code), but not to 1/2^24 of its size.
  const size_t cd = good.find("PK\x01\x02");
  ASSERT_NE(cd, std::string::npos);
  std::string bomb = good;
  bomb[cd + 10] = 8;
  bomb[cd + 24 + 3] = '\x7f';
  EXPECT_NE(messageOf(bomb).find("compressed with method 8"), std::string::npos) << messageOf(bomb);
  // An entry whose size runs past the file.
  std::string oversized = good;
  oversized[cd + 24 + 3] = oversized[cd + 20 + 3] = '\x7f';
  EXPECT_NE(messageOf(oversized).find("more than the file holds"), std::string::npos)
      << messageOf(oversized);
}

// LibTorch's reader leaks miniz's state whenever its constructor throws (a few hundred bytes per
// bad file), so what that constructor checks is checked here first.
TEST(TorchArchive, WhatLibTorchsReaderConstructorRefusesIsRefusedFirst) {
  smartway::testing::TempDir dir;
  writeTensorDict(dir.path() / "w.pt", {{"a", torch::ones({2})}, {"b", torch::zeros({3})}});
  const std::string good = core::readFile(dir.path() / "w.pt");
  const Entry version = entryOf(good, "version");
  ASSERT_GT(version.size, 0u);
  std::string corrupt = good;
  corrupt[version.start] ^= 1;
  EXPECT_NE(messageOf(corrupt).find("fails its CRC"), std::string::npos) << messageOf(corrupt);
  for (const char digit : {'x', '0'}) {  // not a number; older than any format
    std::string unsupported = good;
    unsupported[version.start] = digit;
    fixCrc(unsupported, version);
    EXPECT_NE(messageOf(unsupported).find("file format version"), std::string::npos)
        << messageOf(unsupported);
  }
  std::string encrypted = good;
  encrypted[version.directory + 8] |= 1;
  EXPECT_NE(messageOf(encrypted).find("encrypted"), std::string::npos) << messageOf(encrypted);
  std::string renamed = good;  // the version record renamed: LibTorch finds no version
  renamed[version.name + version.name_size - 1] = 'x';
  EXPECT_NE(messageOf(renamed).find("version record"), std::string::npos) << messageOf(renamed);
  std::string twice = good;  // data/1 renamed data/0
  const Entry second = entryOf(good, "data/1");
  twice[second.name + second.name_size - 1] = '0';
  EXPECT_NE(messageOf(twice).find("appears twice"), std::string::npos) << messageOf(twice);
  std::string flat = good;  // the first entry outside the archive's folder
  const size_t first = good.find("PK\x01\x02");
  for (size_t i = first + 46; i < first + 46 + uint8_t(good[first + 28]); ++i)
    if (flat[i] == '/') flat[i] = '_';
  EXPECT_NE(messageOf(flat).find("not in the archive's folder"), std::string::npos)
      << messageOf(flat);
  // What the fuzzer found leaking before this check.
  EXPECT_NE(messageOf(checkpointFuzzInput("torch_zip_init_leak")), "");
  EXPECT_NE(messageOf(checkpointFuzzInput("torch_zip_init_leak_2")), "");
  // A zip64 record that disagrees with the 32-bit directory (miniz believes the zip64 one).
  EXPECT_NE(messageOf(checkpointFuzzInput("torch_zip64_directory_leak")), "");
  // The version record flagged as a DOS directory, which miniz reads as empty.
  EXPECT_NE(messageOf(checkpointFuzzInput("torch_zip_directory_leak")).find("is a directory"),
            std::string::npos);
}

// Two directory entries may name the same bytes: here record 0 (a's 16 bytes) points at record
// 1's local header. Each storage still gets its own copy, sized by its own claim and read inside
// the file (ASan checks it in the sanitized run), checked against the CRC of the last entry that
// names those bytes (record 1's, whole): `a` reads b's first four floats.
TEST(TorchArchive, TwoEntriesNamingTheSameBytesLoadEachStorageApart) {
  smartway::testing::TempDir dir;
  writeTensorDict(dir / "w.pt", {{"a", torch::zeros({4})}, {"b", torch::arange(1024.f)}});
  std::string zip = core::readFile(dir / "w.pt");
  const Entry a = entryOf(zip, "data/0"), b = entryOf(zip, "data/1");
  ASSERT_EQ(a.size, 16u);
  for (int i = 0; i < 4; ++i) zip[a.directory + 42 + i] = zip[b.directory + 42 + i];
  EXPECT_EQ(messageOf(zip), "");  // a well-formed archive
  const auto d = parseTensorDict(zip, "w.pt");
  EXPECT_TRUE(torch::equal(d.at("a"), torch::arange(4.f)));
  EXPECT_TRUE(torch::equal(d.at("b"), torch::arange(1024.f)));
  EXPECT_NE(d.at("a").storage().data(), d.at("b").storage().data());
}

}  // namespace
}  // namespace smartway::model
