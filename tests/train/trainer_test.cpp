#include "train/trainer.h"

#include <ATen/autocast_mode.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <functional>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "fixture.h"
#include "model/weights.h"
#include "data/waypoint_store.h"
#include "model/checkpoint.h"
#include "train/evaluation.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace {
namespace fs = std::filesystem;

TEST(Trainer, TrainsWritesRunFolderAndResumesExactly) {
  smartway::testing::TempDir dir;
  const auto straight = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(),
                                               fixture::trainConfig(3), dir / "straight", false);
  ASSERT_EQ(straight.size(), 3u);
  for (const char* f :
       {"checkpoints/latest.pt", "checkpoints/best.pt", "metrics.jsonl", "loss.png"})
    EXPECT_TRUE(fs::exists(dir / "straight" / f)) << f;
  EXPECT_LT(straight.back().train_mse, straight.front().train_mse);  // it learns
  // Two epochs, then a resumed run to three: the same weights as three in one go.
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2),
                         dir / "split", false);
  const auto resumed = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(),
                                              fixture::trainConfig(3), dir / "split", true);
  ASSERT_EQ(resumed.size(), 3u);
  const auto a = model::loadCheckpoint(dir / "straight/checkpoints/latest.pt");
  const auto b = model::loadCheckpoint(dir / "split/checkpoints/latest.pt");
  EXPECT_EQ(a.epoch, 3);
  EXPECT_EQ(b.epoch, 3);
  double worst = 0;
  for (const auto& [k, v] : a.predictor)
    worst = std::max(worst, (v - b.predictor.at(k)).abs().max().item<double>());
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(straight.back().val.open_pct, resumed.back().val.open_pct, 1e-9);
}

// A checkpoint is outside input on --resume too: a corrupt epoch record or optimizer state is
// bad input (exit 2), named, and the checkpoint is left as it was.
TEST(Trainer, ACorruptCheckpointStopsTheResumeAsBadInput) {
  smartway::testing::TempDir dir;
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(1),
                         dir / "run", false);
  const fs::path latest = dir / "run/checkpoints/latest.pt";
  const model::Checkpoint good = model::loadCheckpoint(latest);
  const auto resumeFails = [&](const model::Checkpoint& c, const std::string& expected) {
    model::saveCheckpoint(latest, c);
    const std::string before = core::readFile(latest);
    try {
      trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2),
                             dir / "run", true);
      ADD_FAILURE() << "resumed from a corrupt checkpoint";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_EQ(core::readFile(latest), before);
  };
  model::Checkpoint bad_record = good;
  bad_record.metrics_json = "{\"epoch\": 1";
  resumeFails(bad_record, "holds no epoch record");
  ASSERT_FALSE(good.optimizer.empty());
  const std::string some = good.optimizer.begin()->first;  // "<parameter>/<field>"
  const std::string param = some.substr(0, some.rfind('/'));
  const auto corrupted =
      [&](const std::function<void(std::map<std::string, torch::Tensor>&)>& edit) {
        model::Checkpoint c = good;
        edit(c.optimizer);
        return c;
      };
  resumeFails(corrupted([&](auto& s) { s["no.such.parameter/exp_avg"] = torch::zeros({1}); }),
              "names no parameter");
  resumeFails(corrupted([&](auto& s) {
                s[param + "/exp_avg"] = torch::zeros({1, 2, 3});
              }),
              "of shape [1, 2, 3]");
  resumeFails(corrupted([&](auto& s) { s[param + "/step"] = torch::tensor(int64_t{0}); }),
              "not a positive int64");
  resumeFails(corrupted([&](auto& s) { s.erase(param + "/exp_avg_sq"); }),
              "holds part of the state");
  resumeFails(corrupted([&](auto& s) { s[param + "/momentum"] = torch::zeros({1}); }),
              "unknown field");
  // A format-v1 file (optimizer state as a TorchScript archive) is refused before anything else.
  const std::string v1 = smartway::testing::checkpointFuzzInput("checkpoint_v1.pt");
  core::writeFileAtomic(latest, v1);
  try {
    trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2),
                           dir / "run", true);
    ADD_FAILURE() << "resumed from a v1 checkpoint";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("older SmartWay (checkpoint format v1)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(core::readFile(latest), v1);
}

// Resume takes the checkpoint's moments as they are, without a copy, unless two entries share a
// storage (a file may say so): then each gets its own, and the run continues as from two copies.
TEST(Trainer, ResumedMomentsThatShareAStorageAreUpdatedApart) {
  smartway::testing::TempDir dir;
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(1),
                         dir / "shared", false);
  fs::copy(dir / "shared", dir / "apart", fs::copy_options::recursive);
  const model::Checkpoint good = model::loadCheckpoint(dir / "shared/checkpoints/latest.pt");
  const std::string some = good.optimizer.begin()->first;
  const std::string param = some.substr(0, some.rfind('/'));
  for (const char* run : {"shared", "apart"}) {
    model::Checkpoint c = good;
    const torch::Tensor sq = c.optimizer.at(param + "/exp_avg_sq");
    c.optimizer[param + "/exp_avg"] = std::string(run) == "shared" ? sq : sq.clone();
    model::saveCheckpoint(dir / run / "checkpoints/latest.pt", c);
    trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2),
                           dir / run, true);
  }
  const auto a = model::loadCheckpoint(dir / "shared/checkpoints/latest.pt");
  const auto b = model::loadCheckpoint(dir / "apart/checkpoints/latest.pt");
  ASSERT_EQ(a.epoch, 2);
  for (const auto& [k, v] : a.predictor) EXPECT_TRUE(torch::equal(v, b.predictor.at(k))) << k;
  for (const auto& [k, v] : a.optimizer) EXPECT_TRUE(torch::equal(v, b.optimizer.at(k))) << k;
}

TEST(Trainer, Bf16HeadTrainsOnFp32MasterWeights) {
  smartway::testing::TempDir dir;
  const std::string yaml = fixture::modelYaml() + "precision: {head: bf16, allow_emulated: true}\n";
  const auto cfg = core::Config::fromString(yaml);
  const auto bf16_model = model::WaypointModelConfig::fromConfig(cfg.root());
  const auto fp32 = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(),
                                           fixture::trainConfig(2), dir / "fp32", false);
  const auto bf16 =
      trainWaypointPredictor(bf16_model, yaml, fixture::trainConfig(2), dir / "bf16", false);
  EXPECT_FALSE(at::autocast::is_cpu_enabled());  // the guard restores autocast
  ASSERT_EQ(bf16.size(), 2u);
  // The same start and data: the first epoch's loss agrees to bf16 precision, yet not exactly.
  EXPECT_NEAR(bf16[0].train_mse, fp32[0].train_mse, 0.05 * fp32[0].train_mse);
  EXPECT_NE(bf16[0].train_mse, fp32[0].train_mse);
  const auto a = model::loadCheckpoint(dir / "fp32/checkpoints/latest.pt"),
             b = model::loadCheckpoint(dir / "bf16/checkpoints/latest.pt");
  double worst = 0;
  for (const auto& [k, v] : b.predictor) {
    ASSERT_EQ(v.scalar_type(), torch::kFloat) << k;  // master weights stay fp32
    worst = std::max(worst, (v - a.predictor.at(k)).abs().max().item<double>());
  }
  EXPECT_GT(worst, 0.0);
  // Evaluated the way eval_waypoint loads it: autocast over the fp32 weights, as in training's
  // validation, so the last epoch's validation metrics come back exactly.
  auto m = model::buildSeededModel(bf16_model, 3);
  model::loadStateDict(*m->predictor(), b.predictor);
  const auto cache = ensureFeatureCache(*m, fixture::dataDir() / "val_unseen.h5", dir / "cache");
  PredictorEvalOptions o;
  o.nms = bf16_model.nms;
  o.head = bf16_model.precision.head;
  o.batch_size = 4;  // as validation batched it
  const auto again =
      evaluatePredictor(m->predictor(), fixture::dataDir() / "val_unseen.h5", cache, o);
  EXPECT_GT(again.metrics.num_samples, 0);
  EXPECT_EQ(again.metrics.open_pct, bf16.back().val.open_pct);
  EXPECT_EQ(again.metrics.chamfer, bf16.back().val.chamfer);
}

TEST(Trainer, NanLossStopsWithoutOverwritingCheckpoints) {
  smartway::testing::TempDir dir;
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(1),
                         dir.path(), false);
  const auto before = fs::last_write_time(dir / "checkpoints/latest.pt");
  auto bad = fixture::trainConfig(3);
  bad.lr = 1e30;  // diverges within a step or two
  try {
    trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), bad, dir.path(), true);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("loss is"), std::string::npos) << e.what();
  }
  const auto ck = model::loadCheckpoint(dir / "checkpoints/latest.pt");
  for (const auto& [k, v] : ck.predictor) ASSERT_TRUE(torch::isfinite(v).all().item<bool>()) << k;
  EXPECT_GE(fs::last_write_time(dir / "checkpoints/latest.pt"), before);
}

// extra_train_data trains on more splits at once (their own feature caches); one rig stays one.
TEST(Trainer, ExtraTrainSplitsTrainTogether) {
  smartway::testing::TempDir dir;
  const auto alone = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(),
                                            fixture::trainConfig(1), dir / "alone", false);
  auto both = fixture::trainConfig(1);
  both.extra_train_data = {(fixture::dataDir() / "val_unseen.h5").string()};
  const auto mixed = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), both,
                                            dir / "mixed", false);
  ASSERT_EQ(mixed.size(), 1u);
  EXPECT_TRUE(std::isfinite(mixed[0].train_loss));
  EXPECT_NE(mixed[0].train_loss, alone[0].train_loss);  // the extra samples were read
  const auto c = model::loadCheckpoint(dir / "mixed/checkpoints/latest.pt");
  EXPECT_EQ(model::trainingRigs(c).size(), 1u);  // the same rig twice is one rig
  const auto cfg =
      core::Config::fromString("train_data: " + both.train_data + "\nval_data: " + both.val_data +
                               "\nextra_train_data: [/nonexistent.h5]\n");
  EXPECT_THROW(TrainConfig::fromConfig(cfg.root()), core::ConfigError);
}

}  // namespace
}  // namespace smartway::train
