// scripts/convert_cwp_data.py on a tiny data set the test writes in WZ's format.
#include <gtest/gtest.h>

#include "data/waypoint_store.h"
#include "testing/support.h"

namespace smartway::data {
namespace {

const char* kMakeWz = R"(
import json, pickle, sys, numpy as np
out = sys.argv[1]
target = np.zeros((120, 12)); target[0, 5] = 10.0; target[30, 2] = 9.0
obstacle = np.ones((120, 12), dtype=int); obstacle[:, :8] = 0
data = {"17DRP5sb8fy": {
  "node_a": {"target": target.tolist(), "obstacle": obstacle.tolist(), "weight": np.ones((120, 12)).tolist(),
             "source_pos": [1.5, -2.0], "target_pos": [[1.5, -0.5], [4.0, -2.0], [9.0, 9.0]]},
  "node_b": {"target": target.tolist(), "obstacle": obstacle.tolist(), "weight": np.ones((120, 12)).tolist(),
             "source_pos": [0.0, 0.0], "target_pos": []}}}
json.dump(data, open(out + "/wz.json", "w"))
for node in ("node_a", "node_b"):
    rgb = np.full((12, 224, 224, 3), 7, np.uint8); rgb[3, 0, 0] = (1, 2, 3)
    depth = np.full((12, 256, 256, 1), 0.23, np.float16)   # every pixel 2.3 m away
    pickle.dump({"rgb": rgb, "depth": depth}, open(out + "/imgs/17DRP5sb8fy_%s_mp3d_imgs.pkl" % node, "wb"))
)";

TEST(ConvertCwp, WzFormatBecomesOurSchema) {
  smartway::testing::TempDir dir;
  std::filesystem::create_directories(dir / "imgs");
  smartway::testing::writeText(dir / "make.py", kMakeWz);
  auto r = smartway::testing::runCommand(smartway::testing::python() + " " +
                                         (dir / "make.py").string() + " " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/convert_cwp_data.py --json " +
      (dir / "wz.json").string() + " --images " + (dir / "imgs").string() + " --out " +
      (dir / "train.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const WaypointReader reader(dir / "train.h5");
  ASSERT_EQ(reader.size(), 2);
  EXPECT_EQ(reader.rig().rgb.width, 224);
  const auto a = reader.read(0);
  EXPECT_EQ(a.scene_id, "17DRP5sb8fy");
  EXPECT_EQ(a.viewpoint_id, "node_a");
  EXPECT_EQ(a.position, (Vec3{1.5f, 0.f, -2.f}));
  EXPECT_FLOAT_EQ(a.yaw, static_cast<float>(core::kPi));
  EXPECT_FLOAT_EQ(a.target[cellIndex(0, 5)], 10.f);
  EXPECT_FLOAT_EQ(a.target[cellIndex(30, 2)], 9.f);
  EXPECT_EQ(a.obstacle[cellIndex(4, 7)], 0);
  EXPECT_EQ(a.obstacle[cellIndex(4, 8)], 1);
  ASSERT_EQ(a.neighbours.size(), 3u);  // all neighbours kept, the far one too
  EXPECT_EQ(a.neighbours[2], (Vec3{9.f, 0.f, 9.f}));
  EXPECT_EQ(a.rgb[3].at(0, 0, 2), 3);
  EXPECT_NEAR(a.depth[5].at(100, 100), 0.23f, 1e-3);
  // Occupancy from the depth: the nearest points (the view centres, 2.3 m) close rows at 2.5 m.
  EXPECT_EQ(a.occupancy[cellIndex(0, 8)], 1);  // 2.25 m <= 2.3 m: free
  EXPECT_EQ(a.occupancy[cellIndex(0, 9)], 0);  // 2.5 m: blocked
  EXPECT_TRUE(reader.read(1).neighbours.empty());
}

TEST(ConvertCwp, MissingPickleExitsTwo) {
  smartway::testing::TempDir dir;
  std::filesystem::create_directories(dir / "imgs");
  smartway::testing::writeText(
      dir / "wz.json",
      R"({"s": {"n": {"target": [], "obstacle": [], "source_pos": [0, 0], "target_pos": []}}})");
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/convert_cwp_data.py --json " +
      (dir / "wz.json").string() + " --images " + (dir / "imgs").string() + " --out " +
      (dir / "x.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing image pickle"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));
}

}  // namespace
}  // namespace smartway::data
