#include "model/weights.h"

#include <gtest/gtest.h>

#include <fstream>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "testing/support.h"

namespace smartway::model {
namespace {

struct TinyImpl : torch::nn::Module {
  TinyImpl() {
    fc = register_module("fc", torch::nn::Linear(3, 2));
    bn = register_module("bn", torch::nn::BatchNorm1d(2));
  }
  torch::nn::Linear fc{nullptr};
  torch::nn::BatchNorm1d bn{nullptr};
};

TEST(Weights, RoundTripAndPythonReadsIt) {
  smartway::testing::TempDir dir;
  TinyImpl a;
  writeTensorDict(dir / "w.pt", stateDict(a));
  TinyImpl b;
  const auto report = loadStateDict(b, dir / "w.pt");
  EXPECT_EQ(
      report.loaded,
      7);  // fc.weight, fc.bias, bn.{weight, bias, running_mean, running_var, num_batches_tracked}
  EXPECT_TRUE(torch::equal(a.fc->weight, b.fc->weight));
  // Full unpickling: torch::pickle_save tags its typed dicts (torch.jit._pickle.restore_type_tag),
  // which 1.13's weights_only loader refuses; the file is this test's own.
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " -c \"import torch; d = torch.load('" +
      (dir / "w.pt").string() +
      "'); assert d['fc.weight'].shape == (2, 3), d.keys(); print(sorted(d))\"");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// writeTorchFile streams what torch::pickle_save builds in memory: the same bytes, so Python and
// every reader of pickle_save's files read it, shared storages and nested dicts included.
TEST(Weights, StreamedFileHasPickleSavesBytes) {
  smartway::testing::TempDir dir;
  const auto base = torch::arange(12, torch::kFloat);
  c10::Dict<std::string, torch::Tensor> tensors;
  tensors.insert("w", base.reshape({3, 4}));
  tensors.insert("view", base.slice(0, 2, 6));  // shares w's storage
  tensors.insert("steps", torch::tensor({7}, torch::kLong));
  c10::impl::GenericDict dict(c10::StringType::get(), c10::AnyType::get());
  dict.insert("format", std::string("test"));
  dict.insert("tensors", tensors);
  dict.insert("value", 0.5);
  const torch::IValue value(dict);
  writeTorchFile(dir / "s.pt", value);
  const auto expected = torch::pickle_save(value);
  EXPECT_EQ(core::readFile(dir / "s.pt"), std::string(expected.begin(), expected.end()));
  const auto back = unpickle(core::readFile(dir / "s.pt"), "s.pt").toGenericDict();
  const auto t = tensorMapOf(back.at("tensors"), "tensors");
  EXPECT_TRUE(torch::equal(t.at("view"), base.slice(0, 2, 6)));
}

// unpickleFile reads in place: a 64 MB tensor costs 64 MB while it loads, where reading the
// file's bytes first costs 128 (the bytes and the tensor).
TEST(Weights, AFileLoadsWithoutItsBytesInMemory) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator and shadow memory change what is resident";
#endif
  smartway::testing::TempDir dir;
  const auto big = torch::rand({16, 1 << 20});  // 64 MiB of fp32
  writeTensorDict(dir / "big.pt", {{"w", big}});
  if (!smartway::testing::resetPeakResident())
    GTEST_SKIP() << "/proc/self/clear_refs cannot reset the peak here";
  const long before = smartway::testing::peakResidentKb();
  auto loaded = tensorMapOf(unpickleFile(dir / "big.pt", "big.pt"), "big.pt");
  const long grown = smartway::testing::peakResidentKb() - before;
  EXPECT_TRUE(torch::equal(loaded.at("w"), big));
  EXPECT_LT(grown, 80 * 1024) << "peak grew by " << grown << " kB";
  EXPECT_GT(grown, 56 * 1024) << "peak grew by " << grown << " kB";  // the tensor itself
  EXPECT_THROW(unpickleFile(dir / "missing.pt", "missing.pt"), core::InputError);
}

// The values of `unread` keys are None and their records never touched: a 64 MiB tensor left
// unread does not reach the process's peak.
TEST(Weights, UnreadEntriesCostNothing) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator and shadow memory change what is resident";
#endif
  smartway::testing::TempDir dir;
  const auto small = torch::arange(6.f);
  c10::impl::GenericDict dict(c10::StringType::get(), c10::AnyType::get());
  dict.insert("big", torch::rand({16, 1 << 20}));  // 64 MiB of fp32
  dict.insert("small", small);
  writeTorchFile(dir / "d.pt", dict);
  if (!smartway::testing::resetPeakResident())
    GTEST_SKIP() << "/proc/self/clear_refs cannot reset the peak here";
  const long before = smartway::testing::peakResidentKb();
  const auto back = unpickleFile(dir / "d.pt", "d.pt", {"big", "absent"}).toGenericDict();
  const long grown = smartway::testing::peakResidentKb() - before;
  EXPECT_TRUE(back.at("big").isNone());
  EXPECT_TRUE(torch::equal(back.at("small").toTensor(), small));
  EXPECT_LT(grown, 16 * 1024) << "peak grew by " << grown << " kB";
}

// A write that fails halfway (here: the file-size limit, EFBIG) inside the archive's writer is an
// EnvironmentError saying why, and the file it would have replaced is untouched. In a child: the
// limit is per process.
TEST(Weights, FailedStreamedWriteIsAnErrorAndKeepsTheOldFile) {
  smartway::testing::TempDir dir;
  const auto file = dir / "w.pt";
  writeTensorDict(file, {{"old", torch::zeros({4})}});
  const auto old = core::readFile(file);
  const std::map<std::string, torch::Tensor> big{{"w", torch::ones({1 << 18})}};  // 1 MiB
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{64 << 10, 64 << 10};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      writeTensorDict(file, big);
    } catch (const core::EnvironmentError& e) {
      ::_exit(std::string(e.what()).find("File too large") != std::string::npos ? 3 : 4);
    }
    ::_exit(5);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);  // 4: another message, 5: no error at all
  EXPECT_EQ(core::readFile(file), old);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left
}

// A checkpoint that pickles a Python object (as habitat's DD-PPO ones pickle their config): the
// export script's safe loader refuses it, and takes it only with --trust-pickle.
TEST(Weights, ExportScriptRefusesPickledObjectsUnlessTrusted) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(
      dir / "make.py",
      "import argparse, sys, torch\n"
      "torch.save({'state_dict': {'actor_critic.net.visual_encoder.w': torch.ones(2)},\n"
      "            'config': argparse.Namespace(lr=1)}, sys.argv[1])\n");
  const std::string py = smartway::testing::python();
  ASSERT_EQ(smartway::testing::runCommand(py + " " + (dir / "make.py").string() + " " +
                                          (dir / "in.pth").string())
                .exit_code,
            0);
  const std::string cmd =
      py + " " + (smartway::testing::projectRoot() / "scripts/export_weights.py").string() + " " +
      (dir / "in.pth").string() + " " + (dir / "out.pt").string();
  auto r = smartway::testing::runCommand(cmd);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--trust-pickle"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.pt"));
  r = smartway::testing::runCommand(cmd + " --trust-pickle");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(readTensorDict(dir / "out.pt").size(), 1u);
}

TEST(Weights, ProblemsAreNamed) {
  TinyImpl m;
  auto sd = stateDict(m);
  sd.erase("fc.bias");
  sd["extra.weight"] = torch::zeros({1});
  sd["bn.weight"] = torch::zeros({5});
  try {
    loadStateDict(m, sd);
    FAIL();
  } catch (const core::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("missing keys: fc.bias"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unexpected keys: extra.weight"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bn.weight (file [5], model [2])"), std::string::npos) << msg;
  }
  // Ignored keys by exact name or prefix.
  sd = stateDict(m);
  sd["extra.weight"] = torch::zeros({1});
  sd["aux.a"] = torch::zeros({1});
  EXPECT_EQ(loadStateDict(m, sd, {"", {"extra.weight", "aux."}}).ignored.size(), 2u);
}

TEST(Weights, PrefixIsStripped) {
  TinyImpl m;
  std::map<std::string, torch::Tensor> sd;
  for (const auto& [k, v] : stateDict(m)) sd["actor_critic.net.visual_encoder." + k] = v;
  EXPECT_EQ(loadStateDict(m, sd, {"actor_critic.net.visual_encoder.", {}}).loaded, 7);
}

TEST(Weights, BadFilesAreInputErrors) {
  smartway::testing::TempDir dir;
  TinyImpl m;
  EXPECT_THROW(loadStateDict(m, dir / "missing.pt"), core::InputError);
  smartway::testing::writeText(dir / "junk.pt", "not a pickle");
  EXPECT_THROW(loadStateDict(m, dir / "junk.pt"), core::InputError);
  const auto r = smartway::testing::runCommand(smartway::testing::python() +
                                               " -c \"import torch; torch.save({'a': 1}, '" +
                                               (dir / "nontensor.pt").string() + "')\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THROW(readTensorDict(dir / "nontensor.pt"), core::InputError);
}

std::string messageOf(const std::string& bytes) {
  try {
    unpickle(bytes, "c.pt");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

// Views are kept as Python saved them (offset and strides into a larger storage); a view that
// claims more than its storage holds is refused (found by the checkpoint fuzzer: LibTorch 1.13
// rebuilt it and the reader copied past the buffer).
TEST(Weights, ViewsInsideTheirStorageLoadAndOthersAreRefused) {
  smartway::testing::TempDir dir;
  const auto r = smartway::testing::runCommand(smartway::testing::python() +
                                               " -c \"import torch; t = torch.arange(12.).view(3, "
                                               "4); torch.save({'v': t[:, 1:3], 'w': t}, '" +
                                               (dir / "views.pt").string() + "')\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto d = readTensorDict(dir / "views.pt");
  EXPECT_TRUE(torch::equal(d.at("v"), torch::arange(12.).view({3, 4}).slice(1, 1, 3)));
  // Both name one storage record: it is read once and shared, as Python's torch.load does.
  EXPECT_EQ(d.at("v").storage().data(), d.at("w").storage().data());
  EXPECT_NE(messageOf(smartway::testing::checkpointFuzzInput("torch_tensor_past_storage"))
                .find("does not fit in its storage"),
            std::string::npos)
      << messageOf(smartway::testing::checkpointFuzzInput("torch_tensor_past_storage"));
  // A storage said to hold more than its record: LibTorch sized it by the pickle's claim and the
  // checkpoint reader copied past the record's 16 bytes (found by the fuzzer).
  const std::string past_record =
      messageOf(smartway::testing::checkpointFuzzInput("torch_storage_past_record"));
  EXPECT_NE(past_record.find("its record holds 16"), std::string::npos) << past_record;
}

// A tensor record whose bytes changed after writing fails its zip CRC (Python's torch.load and
// LibTorch's reader never check it: one flipped byte there loads as a different weight).
TEST(Weights, ATensorRecordThatFailsItsCrcIsRefused) {
  smartway::testing::TempDir dir;
  writeTensorDict(dir / "w.pt", {{"w", torch::zeros({1000})}});
  std::string bytes = core::readFile(dir / "w.pt");
  const size_t data = bytes.find(std::string(4000, '\0'));
  ASSERT_NE(data, std::string::npos);
  bytes[data + 100] = 1;
  smartway::testing::writeText(dir / "w.pt", bytes);
  try {
    readTensorDict(dir / "w.pt");
    ADD_FAILURE() << "a corrupt tensor record loaded";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fails its CRC"), std::string::npos) << e.what();
  }
  EXPECT_NE(messageOf(bytes).find("fails its CRC"), std::string::npos) << messageOf(bytes);
  // A file without CRCs (newer torch.save under set_crc32_options(False) records 0 in
  // every directory entry) loads as it is: there is nothing to check it against.
  for (size_t at = bytes.find("PK\x01\x02"); at != std::string::npos;
       at = bytes.find("PK\x01\x02", at + 4))
    for (int i = 0; i < 4; ++i) bytes[at + 16 + i] = 0;
  const auto loaded = parseTensorDict(bytes, "w.pt");
  EXPECT_EQ(loaded.at("w").nonzero().numel(), 1);
}

}  // namespace
}  // namespace smartway::model
