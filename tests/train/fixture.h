#pragma once
// A tiny waypoint dataset (two procedural houses, depth at the 256 px the DD-PPO encoder takes)
// and a depth-only training config over it, made once per test process.
#include <filesystem>
#include <string>

#include "core/config.h"
#include "data/dataset_builder.h"
#include "testing/support.h"
#include "train/trainer.h"

namespace smartway::train::fixture {

inline const std::filesystem::path& dataDir() {
  static smartway::testing::TempDir* dir = [] {
    auto* d = new smartway::testing::TempDir();
    const auto cfg = core::Config::fromString(
        "camera: {rgb: {width: 32, height: 32}, depth: {width: 256, height: 256}}\n"
        "house: {min_rooms: 3, max_rooms: 3}\n"
        "procedural: {train: {count: 1, seed: 1}, val_unseen: {count: 1, seed: 500}}\n"
        "val_seen_fraction: 0\ngraph: {max_viewpoints: 10}\nvis_samples: 0\n");
    data::buildWaypointDataset(data::DatasetConfig::fromConfig(cfg.root()), d->path(), 2);
    return d;
  }();
  return dir->path();
}

inline std::string modelYaml() {
  return "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\nweights: {depth: '', "
         "predictor: ''}\n";
}

inline model::WaypointModelConfig modelConfig() {
  const auto cfg = core::Config::fromString(modelYaml());
  return model::WaypointModelConfig::fromConfig(cfg.root());
}

inline TrainConfig trainConfig(int epochs) {
  TrainConfig c;
  c.train_data = (dataDir() / "train.h5").string();
  c.val_data = (dataDir() / "val_unseen.h5").string();
  c.epochs = epochs;
  c.batch_size = 4;
  c.lr = 1e-4;
  c.seed = 3;
  return c;
}

}  // namespace smartway::train::fixture
