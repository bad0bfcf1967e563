// train_waypoint, eval_waypoint and export_torchscript end to end through their binaries.
#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <set>

#include "core/config.h"
#include "core/json_io.h"
#include "fixture.h"
#include "model/checkpoint.h"
#include "model/weights.h"

namespace smartway::train {
namespace {
namespace fs = std::filesystem;
using smartway::testing::runCommand;

std::string bin(const std::string& name) { return (smartway::testing::binDir() / name).string(); }

// A trained run folder (one epoch) in `dir`.
void trainOnce(const fs::path& dir, const std::string& model_extra = "") {
  smartway::testing::writeText(dir / "train.yaml", "threads: 2\nmodel:\n  rgb_encoder: none\n  fusion: depth_only\n"
                               "  random_init: true\n" + model_extra + "train:\n  train_data: " + (fixture::dataDir() / "train.h5").string() +
                               "\n  val_data: " + (fixture::dataDir() / "val_unseen.h5").string() +
                               "\n  epochs: 1\n  batch_size: 4\n  lr: 1.0e-4\n");
  const auto r = runCommand(bin("train_waypoint") + " --config " + (dir / "train.yaml").string() + " --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

TEST(TrainApps, EvalWritesTheTableAndExactKeys) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path());
  const auto r = runCommand(bin("eval_waypoint") + " --checkpoint " + (dir / "run/checkpoints/best.pt").string() +
                            " --data " + (fixture::dataDir() / "val_unseen.h5").string() + " --vis 2 --out " +
                            (dir / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("baseline: free space"), std::string::npos) << r.output;
  const auto m = core::readJson(dir / "eval/metrics.json");
  std::set<std::string> keys;
  for (const auto& [k, v] : m.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"num_delta_abs", "num_delta", "open_pct", "open_occ_pct", "wayscore",
                                         "pred_distance", "chamfer", "hausdorff", "num_samples", "protocol", "camera_rig"}));
  EXPECT_FALSE(m.at("camera_rig").at("changed").get<bool>());
  EXPECT_EQ(m.at("protocol"), "default");
  EXPECT_TRUE(fs::exists(dir / "eval/baselines.json"));
  EXPECT_FALSE(fs::is_empty(dir / "eval/vis"));
}

TEST(TrainApps, Bf16CheckpointEvaluatesAndExports) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path(), "  precision: {head: bf16}\n");
  const auto ckpt = (dir / "run/checkpoints/best.pt").string();
  auto r = runCommand(bin("eval_waypoint") + " --checkpoint " + ckpt + " --data " +
                      (fixture::dataDir() / "val_unseen.h5").string() + " --vis 2 --out " + (dir / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::is_empty(dir / "eval/vis"));
  r = runCommand(bin("export_torchscript") + " --checkpoint " + ckpt + " --out " + (dir / "m.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto m = torch::jit::load((dir / "m.pt").string());
  const auto logits = m.forward({torch::randn({12, 1}), torch::rand({12, 128, 4, 4})}).toTensor();
  EXPECT_EQ(logits.scalar_type(), torch::kFloat);  // float in, float out around the bf16 head
  EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{1, 120, 12}));
}

TEST(TrainApps, EveryShippedWaypointConfigResolves) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator("configs/waypoint")) {
    const auto cfg = core::Config::fromFile(entry.path().string(),
                                            {"train.train_data=" + (fixture::dataDir() / "train.h5").string(),
                                             "train.val_data=" + (fixture::dataDir() / "val_unseen.h5").string()});
    const auto root = cfg.root();
    root.getInt("threads", 0);
    const auto m = model::WaypointModelConfig::fromConfig(root.section("model"));
    TrainConfig::fromConfig(root.section("train"));
    EXPECT_NO_THROW(cfg.checkAllKeysUsed()) << entry.path();
    if (entry.path().stem() == "smartway_bf16") {
      EXPECT_EQ(m.precision.head, model::Precision::kBf16);
    }
    ++checked;
  }
  EXPECT_GE(checked, 7);
}

TEST(TrainApps, BadInputExitsTwo) {
  smartway::testing::TempDir dir;
  auto r = runCommand(bin("eval_waypoint") + " --checkpoint /nonexistent.pt --data " +
                      (fixture::dataDir() / "val_unseen.h5").string() + " --out " + (dir / "e").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = runCommand(bin("train_waypoint") + " --set train.train_data=/nonexistent.h5 --set train.val_data=/x.h5 --out " +
                 (dir / "t").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  smartway::testing::writeText(dir / "junk.pt", "junk");
  r = runCommand(bin("export_torchscript") + " --checkpoint " + (dir / "junk.pt").string() + " --out " + (dir / "m.pt").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(TrainApps, TorchScriptRunsInPythonAndCppLikeTheModel) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path());
  const auto ckpt = dir / "run/checkpoints/best.pt";
  auto r = runCommand(bin("export_torchscript") + " --checkpoint " + ckpt.string() + " --out " + (dir / "model.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The C++ model from the same checkpoint, on fixed features.
  const auto c = model::loadCheckpoint(ckpt);
  auto model = model::buildSeededModel(model::modelConfigOf(c), static_cast<uint64_t>(c.seed));
  model::loadStateDict(*model->predictor(), c.predictor);
  model->predictor()->eval();
  torch::manual_seed(11);
  const auto rgb = torch::randn({12, 1}), depth = torch::randn({12, 128, 4, 4});
  torch::NoGradGuard no_grad;
  const auto expected = model->predictor()->forward(rgb, depth);
  auto scripted = torch::jit::load((dir / "model.pt").string());
  const auto cpp = scripted.forward({rgb, depth}).toTensor();
  EXPECT_LT((cpp - expected).abs().max().item<double>(), 1e-5);
  // Python's torch.jit.load on the same inputs.
  model::writeTensorDict(dir / "io.pt", {{"rgb", rgb}, {"depth", depth}, {"expected", expected}});
  const std::string script = "import torch\nio = torch.load('" + (dir / "io.pt").string() + "')\n"
                             "m = torch.jit.load('" + (dir / "model.pt").string() + "')\n"
                             "d = (m(io['rgb'], io['depth']) - io['expected']).abs().max().item()\n"
                             "assert d < 1e-5, d\nprint('max diff', d)\n";
  smartway::testing::writeText(dir / "check.py", script);
  r = runCommand(smartway::testing::python() + " " + (dir / "check.py").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace smartway::train
