// End-to-end checks of the shared app shape through the smallest app, smartway_info.
#include "core/run.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "core/atomic_file.h"
#include "testing/support.h"

namespace smartway::core {
namespace {
using smartway::testing::runCommand;

std::string info() { return (smartway::testing::binDir() / "smartway_info").string(); }

TEST(Run, SmokeConfigRunsAndWritesRunFolder) {
  smartway::testing::TempDir dir;
  const auto r = runCommand(info() + " --config configs/smoke/smartway_info.yaml --out " +
                            dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("turtlebot4_oakd_pro"), std::string::npos) << r.output;
  const std::string resolved = readFile(dir / "config.yaml");
  EXPECT_NE(resolved.find("camera_height_m: 0.7"), std::string::npos) << resolved;
  EXPECT_NE(readFile(dir / "log.txt").find("smartway_info"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "info.json"));
}

TEST(Run, CliOverridesApply) {
  smartway::testing::TempDir dir;
  const auto r = runCommand(info() +
                            " --config configs/smoke/smartway_info.yaml --set camera.rgb.width=64"
                            " --set camera.camera_height_m=0.5 --out " +
                            dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string resolved = readFile(dir / "config.yaml");
  EXPECT_NE(resolved.find("width: 64"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("camera_height_m: 0.5"), std::string::npos) << resolved;
}

TEST(Run, UnknownKeyExitsTwoAndNamesIt) {
  const auto r =
      runCommand(info() + " --config configs/smoke/smartway_info.yaml --set camera.rgb.widht=64");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("camera.rgb.widht"), std::string::npos) << r.output;
}

TEST(Run, WrongTypeExitsTwoAndNamesFile) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "bad.yaml", "camera: {num_views: twelve}\n");
  const auto r = runCommand(info() + " --config " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("camera.num_views"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml"), std::string::npos) << r.output;
}

TEST(Run, MissingConfigFileAndBadFlagsExitTwo) {
  EXPECT_EQ(runCommand(info() + " --config /nonexistent.yaml").exit_code, 2);
  EXPECT_EQ(runCommand(info() + " --no-such-flag").exit_code, 2);
  EXPECT_EQ(runCommand(info() + " --log-level loud").exit_code, 2);
}

// An app's own flags, in process: each type parses, required() and range() refuse with exit 2.
int runWithFlags(std::vector<std::string> args, const std::function<void(AppFlags&)>& add_flags,
                 bool* body_ran = nullptr) {
  args.insert(args.begin(), "flags_app");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return runApp("flags_app", "AppFlags test", static_cast<int>(argv.size()), argv.data(), add_flags,
                [&](Run&) {
                  if (body_ran) *body_ran = true;
                  return 0;
                });
}

TEST(Run, AppFlagsParseEveryTypeAndRefuseMissingOrOutOfRangeValues) {
  std::string text;
  std::filesystem::path path;
  int count = 0;
  std::int64_t batch = 0;
  std::uint64_t seed = 0;
  double heading = 0;
  bool on = false, keep = true;
  auto declare = [&](AppFlags& flags) {
    flags.option("--text", text, "text").required();
    flags.option("--path", path, "path");
    flags.option("--count", count, "count").range(1, 10);
    flags.option("--batch", batch, "batch");
    flags.option("--seed", seed, "seed");
    flags.option("--heading", heading, "heading");
    flags.flag("--on", on, "on");
    flags.flag("!--drop", keep, "drop");
  };
  bool ran = false;
  ASSERT_EQ(runWithFlags({"--text", "hi", "--path", "a/b", "--count", "7", "--batch", "9000000000",
                          "--seed", "18446744073709551615", "--heading", "-12.5", "--on", "--drop"},
                         declare, &ran),
            0);
  EXPECT_TRUE(ran);
  EXPECT_EQ(text, "hi");
  EXPECT_EQ(path, std::filesystem::path("a/b"));
  EXPECT_EQ(count, 7);
  EXPECT_EQ(batch, 9000000000LL);
  EXPECT_EQ(seed, 18446744073709551615ULL);
  EXPECT_DOUBLE_EQ(heading, -12.5);
  EXPECT_TRUE(on);
  EXPECT_FALSE(keep);
  for (const auto& bad :
       std::vector<std::vector<std::string>>{{"--count", "3"},  // --text is required
                                             {"--text", "hi", "--count", "11"},  // out of range
                                             {"--text", "hi", "--count", "0"},
                                             {"--text", "hi", "--count", "x"}}) {  // not a number
    ran = false;
    EXPECT_EQ(runWithFlags(bad, declare, &ran), kExitBadInput) << bad[bad.size() - 1];
    EXPECT_FALSE(ran);
  }
}

TEST(Run, ThreadsFlagSetsTorchThreads) {
  const auto r = runCommand(info() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("threads      2"), std::string::npos) << r.output;
  EXPECT_EQ(applyThreadCount(1), 1);
  EXPECT_THROW(applyThreadCount(-1), InputError);
}

TEST(Run, ARunFolderHasOneWriterAndAKilledWriterLeavesNoStaleLock) {
  smartway::testing::TempDir dir;
  CommonOptions o;
  o.out_dir = (dir / "run").string();
  {
    core::Run first(o, "first");
    try {
      core::Run second(o, "second");
      FAIL() << "two writers on one run folder";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("in use by pid"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("(first)"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(core::Run again(o, "again"));  // released with the first Run
  // Another process holds the lock, then dies by SIGKILL: the app refuses, then runs.
  const std::string lock = (dir / "run" / ".lock").string();
  const std::string log = (dir / "holder.log").string();
  const auto holder = runCommand(
      smartway::testing::python() + " -c \"import fcntl, time; f = open('" + lock +
      "', 'a'); fcntl.flock(f, fcntl.LOCK_EX); print('locked', flush=True); time.sleep(60)\" > " +
      log + " 2>&1 & echo $! > " + (dir / "pid").string() +
      "; for i in $(seq 100); do grep -q locked " + log + " && break; sleep 0.05; done");
  ASSERT_EQ(holder.exit_code, 0) << holder.output;
  auto r = runCommand(info() + " --config configs/smoke/smartway_info.yaml --out " +
                      (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is in use by"), std::string::npos) << r.output;
  ASSERT_EQ(runCommand("kill -9 $(cat " + (dir / "pid").string() + "); sleep 0.3").exit_code, 0);
  r = runCommand(info() + " --config configs/smoke/smartway_info.yaml --out " +
                 (dir / "run").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(Run, TemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  smartway::testing::TempDir dir;
  // A pid that is certainly dead: a child that has exited and been reaped.
  const auto r = runCommand("sh -c 'echo $$'");
  const std::string dead = r.output.substr(0, r.output.find('\n'));
  const std::string live = std::to_string(::getpid());
  for (const auto& name :
       {"out/.metrics.json.tmp." + dead + ".0", "out/checkpoints/.latest.pt.tmp." + dead + ".3",
        "out/.log.tmp." + live + ".0", std::string("out/keep.tmp.1.2")})
    smartway::testing::writeText(dir / name, "x");
  CommonOptions o;
  o.out_dir = (dir / "out").string();
  { core::Run run(o, "test"); }
  EXPECT_FALSE(std::filesystem::exists(dir / ("out/.metrics.json.tmp." + dead + ".0")));
  EXPECT_FALSE(std::filesystem::exists(dir / ("out/checkpoints/.latest.pt.tmp." + dead + ".3")));
  EXPECT_TRUE(
      std::filesystem::exists(dir / ("out/.log.tmp." + live + ".0")));  // its writer may still run
  EXPECT_TRUE(std::filesystem::exists(dir / "out/keep.tmp.1.2"));       // not one of ours
}

}  // namespace
}  // namespace smartway::core
