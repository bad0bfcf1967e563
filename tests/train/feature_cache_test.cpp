#include "train/feature_cache.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/errors.h"
#include "data/waypoint_store.h"
#include "fixture.h"
#include "model/checkpoint.h"

namespace smartway::train {
namespace {
namespace fs = std::filesystem;

TEST(FeatureCache, FeatureCacheIsReusedAndKeyedByWeights) {
  smartway::testing::TempDir dir;
  auto m1 = model::buildSeededModel(fixture::modelConfig(), 1);
  const auto p1 = ensureFeatureCache(*m1, fixture::dataDir() / "train.h5", dir.path());
  const auto stamp = fs::last_write_time(p1);
  EXPECT_EQ(ensureFeatureCache(*m1, fixture::dataDir() / "train.h5", dir.path()), p1);
  EXPECT_EQ(fs::last_write_time(p1), stamp);
  auto m2 =
      model::buildSeededModel(fixture::modelConfig(), 2);  // other random weights: another cache
  EXPECT_NE(ensureFeatureCache(*m2, fixture::dataDir() / "train.h5", dir.path()), p1);
  const FeatureCache cache(p1);
  EXPECT_EQ(cache.size(), data::WaypointReader(fixture::dataDir() / "train.h5").size());
}

// The same path, as many samples, other content (the samples in reverse order): the cache is
// rebuilt from the new file, not reused (found with build_waypoint_data's resume rule: a dataset
// rebuilt in place kept its old features).
TEST(FeatureCache, ADatasetRebuiltInPlaceRebuildsItsCache) {
  smartway::testing::TempDir dir;
  const data::WaypointReader fixture_data(fixture::dataDir() / "train.h5");
  const auto n = fixture_data.size();
  ASSERT_GE(n, 2);
  const auto write = [&](bool reversed) {
    data::WaypointWriter w(dir / "train.h5", fixture_data.rig(), fixture_data.targetsJson());
    for (int64_t i = 0; i < n; ++i) w.append(fixture_data.read(reversed ? n - 1 - i : i));
    w.commit();
  };
  auto m = model::buildSeededModel(fixture::modelConfig(), 1);
  const auto shapes = m->config().predictorOptions();
  write(false);
  const auto path = ensureFeatureCache(*m, dir / "train.h5", dir / "cache");
  const auto first = FeatureCache(path).read({0}, shapes).depth.clone();
  const auto last = FeatureCache(path).read({n - 1}, shapes).depth.clone();
  ASSERT_FALSE(torch::equal(first, last));
  write(true);
  EXPECT_EQ(ensureFeatureCache(*m, dir / "train.h5", dir / "cache"), path);
  EXPECT_TRUE(torch::equal(FeatureCache(path).read({0}, shapes).depth, last));
  write(true);  // written again, the same content: reused
  const auto stamp = fs::last_write_time(path);
  EXPECT_EQ(ensureFeatureCache(*m, dir / "train.h5", dir / "cache"), path);
  EXPECT_EQ(fs::last_write_time(path), stamp);
}

TEST(FeatureCache, DatasetWithImagesTheEncodersCannotTakeIsRejectedBeforeAnyWork) {
  smartway::testing::TempDir dir;
  const auto cfg = core::Config::fromString(
      "camera: {rgb: {width: 32, height: 32}, depth: {width: 32, height: 32}}\n"
      "house: {min_rooms: 3, max_rooms: 3}\nprocedural: {train: {count: 1, seed: 1}}\n"
      "val_seen_fraction: 0\ngraph: {max_viewpoints: 4}\nvis_samples: 0\n");
  data::buildWaypointDataset(data::DatasetConfig::fromConfig(cfg.root()), dir / "data", 2);
  auto exact = fixture::modelConfig();
  exact.input_adapter = model::InputAdapter::kExact;  // resize (the default) would take them
  auto m = model::buildSeededModel(exact, 1);
  try {
    ensureFeatureCache(*m, dir / "data/train.h5", dir / "cache");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth 32x32"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "cache"));  // nothing written
}

}  // namespace
}  // namespace smartway::train
