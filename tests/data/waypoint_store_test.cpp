#include "data/waypoint_store.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "testing/support.h"

namespace smartway::data {
namespace {

core::CameraRigConfig tinyRig() {
  core::CameraRigConfig rig;
  rig.rgb = {8, 6, 90};
  rig.depth.width = 5;
  rig.depth.height = 4;
  return rig;
}

WaypointSample sample(const core::CameraRigConfig& rig, int k) {
  WaypointSample s;
  s.scene_id = "house_" + std::to_string(k);
  s.viewpoint_id = "vp_" + std::to_string(k);
  s.position = {1.f * k, 0.2f, -2.f};
  s.yaw = 0.5f * k;
  for (int v = 0; v < rig.num_views; ++v) {
    core::ImageU8 rgb(rig.rgb.width, rig.rgb.height, 3);
    for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = static_cast<uint8_t>(i * 7 + v + k);
    s.rgb.push_back(rgb);
    core::ImageF32 d(rig.depth.width, rig.depth.height, 1);
    for (size_t i = 0; i < d.data.size(); ++i) d.data[i] = 0.001f * i + 0.01f * v;
    s.depth.push_back(d);
  }
  for (int i = 0; i < kCells; ++i) {
    s.target[i] = 0.01f * i * k;
    s.obstacle[i] = i % 2;
    s.occupancy[i] = i % 3 == 0;
  }
  for (int n = 0; n < k; ++n)
    s.neighbours.push_back({1.f * n, 0.f, 4.f});  // 4 m: past the grid, kept
  return s;
}

TEST(WaypointStore, RoundTrip) {
  smartway::testing::TempDir dir;
  const auto rig = tinyRig();
  {
    WaypointWriter w(dir / "train.h5", rig, R"({"cwp_compat": false})");
    for (int k = 0; k < 3; ++k) w.append(sample(rig, k));
    w.commit();
  }
  const WaypointReader r(dir / "train.h5");
  ASSERT_EQ(r.size(), 3);
  EXPECT_EQ(r.rig().rgb.width, 8);
  EXPECT_EQ(r.rig().depth.height, 4);
  EXPECT_EQ(r.targetsJson(), R"({"cwp_compat": false})");
  for (int k = 0; k < 3; ++k) {
    const auto want = sample(rig, k);
    const auto got = r.read(k);
    EXPECT_EQ(got.scene_id, want.scene_id);
    EXPECT_EQ(got.viewpoint_id, want.viewpoint_id);
    EXPECT_EQ(got.position, want.position);
    EXPECT_FLOAT_EQ(got.yaw, want.yaw);
    EXPECT_EQ(got.target, want.target);
    EXPECT_EQ(got.obstacle, want.obstacle);
    EXPECT_EQ(got.occupancy, want.occupancy);
    EXPECT_EQ(got.neighbours, want.neighbours);
    ASSERT_EQ(got.rgb.size(), 12u);
    EXPECT_EQ(got.rgb[5].data, want.rgb[5].data);
    for (size_t i = 0; i < got.depth[3].data.size(); ++i)
      EXPECT_NEAR(got.depth[3].data[i], want.depth[3].data[i], 1e-3 * want.depth[3].data[i] + 1e-6);
  }
  EXPECT_TRUE(r.read(1, false).rgb.empty());
  EXPECT_THROW(r.read(3), std::out_of_range);
}

// A sequential reader (the feature cache's one pass) keeps less of each dataset in memory and
// reads the same samples in any order, across chunk boundaries (32 samples a chunk for the small
// datasets): only the cache differs.
TEST(WaypointStore, SequentialReaderReadsWhatARandomOneReads) {
  smartway::testing::TempDir dir;
  const auto rig = tinyRig();
  {
    WaypointWriter w(dir / "train.h5", rig, "{}");
    for (int k = 0; k < 40; ++k) w.append(sample(rig, k % 5));
    w.commit();
  }
  const WaypointReader random(dir / "train.h5");
  const WaypointReader sequential(dir / "train.h5", WaypointAccess::kSequential);
  for (int k = 0; k < 40; ++k) {
    const auto a = random.read(39 - k), b = sequential.read(39 - k);
    EXPECT_EQ(a.target, b.target);
    EXPECT_EQ(a.occupancy, b.occupancy);
    EXPECT_EQ(a.neighbours, b.neighbours);
    EXPECT_EQ(a.rgb[11].data, b.rgb[11].data);
  }
}

// content_id follows the samples, not the file: the same samples give the same id, one changed
// byte or another order another; a file written before the attribute reads as "".
TEST(WaypointStore, ContentIdFollowsTheSamples) {
  smartway::testing::TempDir dir;
  const auto rig = tinyRig();
  const auto write = [&](const std::string& name, const std::vector<int>& order, bool touch) {
    WaypointWriter w(dir / name, rig, "{}");
    for (int k : order) {
      auto s = sample(rig, k);
      if (touch && k == 2) s.rgb[11].data.back() ^= 1;
      w.append(s);
    }
    w.commit();
    return WaypointReader(dir / name).contentId();
  };
  const auto a = write("a.h5", {0, 1, 2}, false);
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(write("b.h5", {0, 1, 2}, false), a);
  EXPECT_NE(write("c.h5", {0, 1, 2}, true), a);
  EXPECT_NE(write("d.h5", {2, 1, 0}, false), a);
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " -c \"import h5py; f = h5py.File('" + (dir / "a.h5").string() +
      "', 'a'); del f.attrs['content_id']\" 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(WaypointReader(dir / "a.h5").contentId(), "");
}

TEST(WaypointStore, UncommittedWriterLeavesNothing) {
  smartway::testing::TempDir dir;
  {
    WaypointWriter w(dir / "x.h5", tinyRig());
    w.append(sample(tinyRig(), 1));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(WaypointStore, WrongViewCountIsRejected) {
  smartway::testing::TempDir dir;
  WaypointWriter w(dir / "x.h5", tinyRig());
  auto s = sample(tinyRig(), 1);
  s.rgb.pop_back();
  EXPECT_THROW(w.append(s), core::InputError);
}

TEST(WaypointStore, CorruptOrForeignFilesAreInputErrors) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "junk.h5", "definitely not hdf5");
  EXPECT_THROW(WaypointReader(dir / "junk.h5"), core::InputError);
  EXPECT_THROW(WaypointReader(dir / "missing.h5"), core::InputError);
  // A real file cut in half.
  {
    WaypointWriter w(dir / "ok.h5", tinyRig());
    for (int k = 0; k < 3; ++k) w.append(sample(tinyRig(), k));
    w.commit();
  }
  const std::string bytes = core::readFile(dir / "ok.h5");
  smartway::testing::writeText(dir / "cut.h5", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(
      {
        const WaypointReader r(dir / "cut.h5");
        for (int64_t i = 0; i < r.size(); ++i) r.read(i);
      },
      core::InputError);
}

TEST(WaypointStore, FilesTheFuzzerFoundAreInputErrors) {
  // Mutated files on which HDF5 itself misbehaved (tests/fuzz/hdf5_findings): it leaked, or asked
  // malloc for 4 GiB. Each must still end as an InputError. attribute_use_after_free makes
  // HDF5 read freed memory inside H5Aexists: a bug of HDF5 1.10.8 that no caller can avoid,
  // reported in the README and not opened here.
  const auto dir = smartway::testing::projectRoot() / "tests/fuzz/hdf5_findings";
  for (const char* name : {"layout_leak", "header_length_4gib"}) {
    EXPECT_THROW(
        {
          const WaypointReader r(dir / name);
          for (int64_t i = 0; i < r.size(); ++i) r.read(i, true);
        },
        core::InputError)
        << name;
  }
}

TEST(WaypointStore, WrongSchemaFromH5pyIsInputError) {
  smartway::testing::TempDir dir;
  const std::string script =
      "import h5py, numpy as np\n"
      "f = h5py.File('" +
      (dir / "other.h5").string() +
      "', 'w')\n"
      "f.attrs['schema'] = 'someone.else'\nf['target'] = np.zeros((2, 120, 12), 'f4')\nf.close()\n"
      "g = h5py.File('" +
      (dir / "v9.h5").string() +
      "', 'w')\n"
      "g.attrs['schema'] = 'smartway.waypoints'\ng.attrs['schema_version'] = 9\n"
      "g.attrs['camera_rig'] = '{}'\ng.attrs['targets'] = '{}'\ng.close()\n";
  smartway::testing::writeText(dir / "make.py", script);
  const auto r =
      smartway::testing::runCommand(smartway::testing::python() + " " + (dir / "make.py").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  try {
    WaypointReader reader(dir / "other.h5");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schema"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WaypointReader(dir / "v9.h5"), core::InputError);
}

TEST(WaypointStore, H5pyReadsOurFile) {
  smartway::testing::TempDir dir;
  {
    WaypointWriter w(dir / "t.h5", tinyRig());
    for (int k = 0; k < 2; ++k) w.append(sample(tinyRig(), k));
    w.commit();
  }
  const std::string script =
      "import h5py, numpy as np\n"
      "f = h5py.File('" +
      (dir / "t.h5").string() +
      "', 'r')\n"
      "assert f['depth'].dtype == np.float16, f['depth'].dtype\n"
      "assert f['rgb'].shape == (2, 12, 6, 8, 3)\n"
      "assert f.attrs['schema_version'] == 1\n"
      "assert abs(float(f['depth'][1, 3, 0, 2]) - (0.002 + 0.03)) < 1e-4\n"
      "assert list(f['neighbour_offsets'][:]) == [0, 0, 1]\n"
      "assert f['scene_id'][1].decode() == 'house_1'\n"
      "print('ok')\n";
  smartway::testing::writeText(dir / "read.py", script);
  const auto r =
      smartway::testing::runCommand(smartway::testing::python() + " " + (dir / "read.py").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(WaypointStore, HalfConversionMatchesIeee) {
  for (float v : {0.f, 1.f, -2.5f, 0.333333f, 65504.f, 1e-5f, 6.1e-5f, 0.1f})
    EXPECT_NEAR(halfToFloat(floatToHalf(v)), v, std::abs(v) * 1e-3f + 1e-7f) << v;
  EXPECT_EQ(floatToHalf(1.f), 0x3C00);
  EXPECT_EQ(floatToHalf(-2.f), 0xC000);
  EXPECT_EQ(floatToHalf(65520.f), 0x7C00);  // rounds to infinity
  EXPECT_TRUE(std::isinf(halfToFloat(0x7C00)));
}

}  // namespace
}  // namespace smartway::data
