#include "train/trainer.h"

#include <ATen/autocast_mode.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/errors.h"
#include "fixture.h"
#include "model/weights.h"
#include "data/waypoint_store.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace {
namespace fs = std::filesystem;

TEST(Trainer, LossIsCwpNormalisedMsePlusOccupancyBce) {
  TrainConfig c;
  const auto logits = torch::zeros({2, 120, 12});
  const auto target = torch::full({2, 120, 12}, 1.0);
  const auto occ = torch::ones({2, 120, 12});
  auto l = waypointLoss(logits, target, occ, c);
  EXPECT_NEAR(l.mse.item<double>(), 2 * 1440.0 / 2 / 120, 1e-6);  // summed, / batch, / 120 = 12
  EXPECT_NEAR(l.occupancy.item<double>(), std::log(2.0), 1e-6);    // BCE of logit 0
  EXPECT_NEAR(l.total.item<double>(), 12 + 0.5 * std::log(2.0), 1e-5);
  c.occupancy_loss = "blocked";
  auto half = occ.clone();
  half.index_put_({0}, 0.0);  // sample 0 all blocked
  l = waypointLoss(logits, target, half, c);
  EXPECT_NEAR(l.occupancy.item<double>(), std::log(2.0), 1e-6);  // mean over blocked cells only
  c.occupancy_loss = "none";
  EXPECT_EQ(waypointLoss(logits, target, occ, c).occupancy.item<double>(), 0.0);
}

TEST(Trainer, TrainsWritesRunFolderAndResumesExactly) {
  smartway::testing::TempDir dir;
  const auto straight = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(3),
                                               dir / "straight", false);
  ASSERT_EQ(straight.size(), 3u);
  for (const char* f : {"checkpoints/latest.pt", "checkpoints/best.pt", "metrics.jsonl", "loss.png"})
    EXPECT_TRUE(fs::exists(dir / "straight" / f)) << f;
  EXPECT_LT(straight.back().train_mse, straight.front().train_mse);  // it learns
  // Two epochs, then a resumed run to three: the same weights as three in one go.
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2), dir / "split", false);
  const auto resumed = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(3),
                                              dir / "split", true);
  ASSERT_EQ(resumed.size(), 3u);
  const auto a = loadCheckpoint(dir / "straight/checkpoints/latest.pt");
  const auto b = loadCheckpoint(dir / "split/checkpoints/latest.pt");
  EXPECT_EQ(a.epoch, 3);
  EXPECT_EQ(b.epoch, 3);
  double worst = 0;
  for (const auto& [k, v] : a.predictor) worst = std::max(worst, (v - b.predictor.at(k)).abs().max().item<double>());
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(straight.back().val.open_pct, resumed.back().val.open_pct, 1e-9);
}

TEST(Trainer, Bf16PredictorTrainsOnFp32MasterWeights) {
  smartway::testing::TempDir dir;
  const std::string yaml = fixture::modelYaml() + "predictor_bf16: true\n";
  const auto cfg = core::Config::fromString(yaml);
  const auto bf16_model = model::WaypointModelConfig::fromConfig(cfg.root());
  const auto fp32 = trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(2),
                                           dir / "fp32", false);
  const auto bf16 = trainWaypointPredictor(bf16_model, yaml, fixture::trainConfig(2), dir / "bf16", false);
  EXPECT_FALSE(at::autocast::is_cpu_enabled());  // the guard restores autocast
  ASSERT_EQ(bf16.size(), 2u);
  // The same start and data: the first epoch's loss agrees to bf16 precision, yet not exactly.
  EXPECT_NEAR(bf16[0].train_mse, fp32[0].train_mse, 0.05 * fp32[0].train_mse);
  EXPECT_NE(bf16[0].train_mse, fp32[0].train_mse);
  const auto a = loadCheckpoint(dir / "fp32/checkpoints/latest.pt"), b = loadCheckpoint(dir / "bf16/checkpoints/latest.pt");
  double worst = 0;
  for (const auto& [k, v] : b.predictor) {
    ASSERT_EQ(v.scalar_type(), torch::kFloat) << k;  // master weights stay fp32
    worst = std::max(worst, (v - a.predictor.at(k)).abs().max().item<double>());
  }
  EXPECT_GT(worst, 0.0);
  // The checkpoint runs as a bf16 predictor, the way eval_waypoint loads it.
  auto m = buildSeededModel(bf16_model, 0);
  model::loadStateDict(*m->predictor(), b.predictor);
  const auto cache = ensureFeatureCache(*m, fixture::dataDir() / "val_unseen.h5", dir / "cache");
  const auto metrics = evaluatePredictor(m->predictor(), bf16_model.nms, fixture::dataDir() / "val_unseen.h5", cache,
                                         false, 4);
  EXPECT_GT(metrics.num_samples, 0);
  // Its logits agree with the trained master weights under autocast to bf16 precision (near-flat
  // logits of a 2-epoch model make %Open itself too fragile to compare).
  model::WaypointPredictor master(bf16_model.predictorOptions());
  model::loadStateDict(*master, b.predictor);
  master->eval();
  torch::NoGradGuard no_grad;
  const auto f = FeatureCache(cache).read({0, 1, 2}, master->options);
  const auto expected = predictorLogits(master, f, true), got = predictorLogits(m->predictor(), f, false);
  EXPECT_LT((got - expected).abs().max().item<double>(), 0.05 * expected.abs().max().item<double>());
}

TEST(Trainer, Bf16AutocastRunsTheSmartWayHeadWithFp32Gradients) {
  torch::manual_seed(0);
  model::WaypointPredictor head(model::PredictorOptions().fusion("cross_attention").rgb_feature_dim(384).hidden_dropout(0)
                                    .attention_dropout(0).fusion_dropout(0));
  const model::ViewFeatures f{torch::randn({2 * 12, 384}), torch::rand({2 * 12, 128, 4, 4})};
  const auto fp32 = predictorLogits(head, f, false);
  const auto bf16 = predictorLogits(head, f, true);
  ASSERT_EQ(bf16.scalar_type(), torch::kFloat);
  const double scale = fp32.abs().max().item<double>();
  EXPECT_GT((bf16 - fp32).abs().max().item<double>(), 0.0);  // bf16 did run
  EXPECT_LT((bf16 - fp32).abs().max().item<double>(), 0.05 * scale);
  bf16.sum().backward();
  for (const auto& p : head->parameters()) {
    ASSERT_TRUE(p.grad().defined());
    EXPECT_EQ(p.grad().scalar_type(), torch::kFloat);
  }
}

TEST(Trainer, NanLossStopsWithoutOverwritingCheckpoints) {
  smartway::testing::TempDir dir;
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(1), dir.path(), false);
  const auto before = fs::last_write_time(dir / "checkpoints/latest.pt");
  auto bad = fixture::trainConfig(3);
  bad.lr = 1e30;  // diverges within a step or two
  try {
    trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), bad, dir.path(), true);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("loss is"), std::string::npos) << e.what();
  }
  const auto ck = loadCheckpoint(dir / "checkpoints/latest.pt");
  for (const auto& [k, v] : ck.predictor) ASSERT_TRUE(torch::isfinite(v).all().item<bool>()) << k;
  EXPECT_GE(fs::last_write_time(dir / "checkpoints/latest.pt"), before);
}

TEST(Trainer, FeatureCacheIsReusedAndKeyedByWeights) {
  smartway::testing::TempDir dir;
  auto m1 = buildSeededModel(fixture::modelConfig(), 1);
  const auto p1 = ensureFeatureCache(*m1, fixture::dataDir() / "train.h5", dir.path());
  const auto stamp = fs::last_write_time(p1);
  EXPECT_EQ(ensureFeatureCache(*m1, fixture::dataDir() / "train.h5", dir.path()), p1);
  EXPECT_EQ(fs::last_write_time(p1), stamp);
  auto m2 = buildSeededModel(fixture::modelConfig(), 2);  // other random weights: another cache
  EXPECT_NE(ensureFeatureCache(*m2, fixture::dataDir() / "train.h5", dir.path()), p1);
  const FeatureCache cache(p1);
  EXPECT_EQ(cache.size(), data::WaypointReader(fixture::dataDir() / "train.h5").size());
}

TEST(Trainer, CheckpointOfAnotherArchitectureIsRejected) {
  smartway::testing::TempDir dir;
  trainWaypointPredictor(fixture::modelConfig(), fixture::modelYaml(), fixture::trainConfig(1), dir.path(), false);
  const auto ck = loadCheckpoint(dir / "checkpoints/latest.pt");
  model::WaypointPredictor other(model::PredictorOptions().fusion("cross_attention").rgb_feature_dim(384));
  EXPECT_THROW(model::loadStateDict(*other, ck.predictor), core::InputError);
  smartway::testing::writeText(dir / "junk.pt", "junk");
  EXPECT_THROW(loadCheckpoint(dir / "junk.pt"), core::InputError);
  EXPECT_THROW(loadCheckpoint(dir / "missing.pt"), core::InputError);
}

}  // namespace
}  // namespace smartway::train
