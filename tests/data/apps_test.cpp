// build_waypoint_data through its binary: killed with SIGKILL at chosen and random moments and
// rerun, it ends with the datasets of an uninterrupted run and takes no partial file as finished.
#include <gtest/gtest.h>
#include <signal.h>

#include "core/atomic_file.h"
#include "core/json_io.h"
#include "testing/support.h"

namespace smartway::data {
namespace {
namespace fs = std::filesystem;
using smartway::testing::runCommand;

// Every dataset and attribute of two HDF5 files, compared in h5py (the files' bytes differ:
// HDF5 stamps object headers with their creation time).
std::string compareHdf5(const fs::path& a, const fs::path& b) {
  const auto r = runCommand(smartway::testing::python() +
                            " -c \"\n"
                            "import h5py, numpy as np, sys\n"
                            "fa, fb = h5py.File('" +
                            a.string() + "', 'r'), h5py.File('" + b.string() +
                            "', 'r')\n"
                            "assert sorted(fa.keys()) == sorted(fb.keys()), (list(fa), list(fb))\n"
                            "assert dict(fa.attrs) == dict(fb.attrs)\n"
                            "for k in fa:\n"
                            "    assert np.array_equal(fa[k][()], fb[k][()]), k\n"
                            "print('equal', len(fa['yaw']))\n\" 2>&1");
  return r.exit_code == 0 ? "" : r.output;
}

TEST(DataApps, BuildWaypointDataKilledAndRerunWritesTheSameData) {
  smartway::testing::TempDir dir;
  const std::string cmd = (smartway::testing::binDir() / "build_waypoint_data").string() +
                          " --config configs/smoke/build_waypoint_data.yaml --out ";
  auto r = runCommand(cmd + (dir / "straight").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path killed = dir / "killed";
  // Killed: half of an atomic write on disk (the first house's scene files); in the middle of the
  // train shard; the train shard landed but not its val_seen shard; train.h5 merged, the other
  // splits not.
  int kills = 0;
  for (const char* point : {"write:*@3", "append:house_000001.h5@4", "renamed:house_000001.h5@1",
                            "renamed:train.h5@1"}) {
    EXPECT_EQ(smartway::testing::runToKillPoint(cmd + killed.string(), dir / "log.txt", point, 300),
              128 + SIGKILL)
        << point << "\n"
        << core::readFile(dir / "log.txt");
    ++kills;
    EXPECT_FALSE(fs::exists(killed / "metrics.json")) << point;
  }
  // And at moments nobody chose, in a folder of its own that still has the whole build ahead:
  // after the kill points above only the last merges are left in `killed`, which a run on a fast
  // host finishes before 300 ms (the whole smoke build takes 0.5 s on a 2-core AVX512_BF16 EPYC).
  const fs::path timed = dir / "timed";
  for (int ms : {300, 1500})
    kills += smartway::testing::killAfter(cmd + timed.string(), dir / "log.txt", ms);
  EXPECT_GE(kills, 5);
  for (const fs::path& out : {killed, timed}) {
    SCOPED_TRACE(out.string());
    r = runCommand(cmd + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* split : {"train.h5", "val_seen.h5", "val_unseen.h5"}) {
      ASSERT_TRUE(fs::exists(out / split)) << split;
      EXPECT_EQ(compareHdf5(dir / "straight" / split, out / split), "") << split;
    }
    int compared = 0;
    for (const char* sub : {"graphs", "scenes"})
      for (const auto& f : fs::directory_iterator(dir / "straight" / sub)) {
        const auto rel = fs::relative(f.path(), dir / "straight");
        ASSERT_TRUE(fs::exists(out / rel)) << rel;
        EXPECT_EQ(core::readFile(f.path()), core::readFile(out / rel)) << rel;  // byte for byte
        ++compared;
      }
    EXPECT_GE(compared, 6);
    for (const auto& f : fs::recursive_directory_iterator(out)) {  // no temporaries left behind
      const std::string name = f.path().filename().string();
      EXPECT_TRUE(name.find(".tmp.") == std::string::npos &&
                  name.find(".partial") == std::string::npos)
          << f.path();
    }
  }
}

// A rerun resumes only shards made with its settings (core/result_settings.h): other targets are
// refused before anything in the folder changes; more houses resume and add their shards.
TEST(DataApps, BuildWaypointDataResumesOnlyUnderTheSettingsItsShardsWereMadeWith) {
  smartway::testing::TempDir dir;
  const std::string cmd = (smartway::testing::binDir() / "build_waypoint_data").string() +
                          " --config configs/smoke/build_waypoint_data.yaml --out " +
                          (dir / "data").string();
  auto r = runCommand(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string train = core::readFile(dir / "data" / "train.h5");
  r = runCommand(cmd + " --set targets.peak=5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("targets.peak: 10 -> 5"), std::string::npos) << r.output;
  EXPECT_EQ(core::readFile(dir / "data" / "train.h5"), train);
  r = runCommand(cmd + " --set procedural.train.count=2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto metrics = core::readFile(dir / "data" / "metrics.json");
  EXPECT_NE(metrics.find("\"scenes_resumed\": 2"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"scenes_built\": 1"), std::string::npos) << metrics;
}

// A listed scene's navmesh file counts too: metrics.json says the navmesh was built, and a rerun
// after habitat's .navmesh appeared beside the mesh is refused, not mixed into the same shards.
TEST(DataApps, AListedSceneNavmeshIsNamedAndKeptByAResume) {
  SMARTWAY_REQUIRE_SHARED(room, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  fs::copy_file(room, dir / "simple_room.glb");
  smartway::testing::writeText(
      dir / "data.yaml",
      "camera: {rgb: {width: 16, height: 16}, depth: {width: 16, height: 16}}\nprocedural: {}\n"
      "scenes:\n  simple_room: {path: " +
          (dir / "simple_room.glb").string() + ", up_axis: z, split: val_unseen}\n");
  const std::string cmd = (smartway::testing::binDir() / "build_waypoint_data").string() +
                          " --config " + (dir / "data.yaml").string() + " --out " +
                          (dir / "data").string();
  auto r = runCommand(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto metrics = core::readJson(dir / "data" / "metrics.json");
  EXPECT_EQ(metrics.at("navmesh"), (nlohmann::json{{"simple_room", "built"}})) << metrics;
  fs::copy_file(smartway::testing::fuzzCorpus("navmesh") / "house.navmesh",
                dir / "simple_room.navmesh");
  r = runCommand(cmd);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("navmesh of simple_room: no file -> "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace smartway::data
