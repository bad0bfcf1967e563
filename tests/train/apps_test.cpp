// train_waypoint, eval_waypoint and export_torchscript end to end through their binaries.
#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <signal.h>

#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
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
  smartway::testing::writeText(
      dir / "train.yaml",
      "threads: 2\nmodel:\n  rgb_encoder: none\n  fusion: depth_only\n"
      "  random_init: true\n" +
          model_extra + "train:\n  train_data: " + (fixture::dataDir() / "train.h5").string() +
          "\n  val_data: " + (fixture::dataDir() / "val_unseen.h5").string() +
          "\n  epochs: 1\n  batch_size: 4\n  lr: 1.0e-4\n");
  const auto r = runCommand(bin("train_waypoint") + " --config " + (dir / "train.yaml").string() +
                            " --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

TEST(TrainApps, EvalWritesTheTableAndExactKeys) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path());
  const auto r = runCommand(bin("eval_waypoint") + " --checkpoint " +
                            (dir / "run/checkpoints/best.pt").string() + " --data " +
                            (fixture::dataDir() / "val_unseen.h5").string() + " --vis 2 --out " +
                            (dir / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("baseline: free space"), std::string::npos) << r.output;
  const auto m = core::readJson(dir / "eval/metrics.json");
  std::set<std::string> keys;
  for (const auto& [k, v] : m.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"num_delta_abs", "num_delta", "open_pct", "open_occ_pct",
                                         "wayscore", "pred_distance", "chamfer", "hausdorff",
                                         "num_samples", "protocol", "camera_rig", "precision"}));
  EXPECT_EQ(m.at("precision").at("head"), "fp32");  // auto on a CPU pinned to no native bf16
  EXPECT_NE(m.at("precision").at("why").get<std::string>().find("head auto -> fp32"),
            std::string::npos);
  EXPECT_FALSE(m.at("camera_rig").at("changed").get<bool>());
  EXPECT_EQ(m.at("protocol"), "default");
  EXPECT_TRUE(fs::exists(dir / "eval/baselines.json"));
  EXPECT_FALSE(fs::is_empty(dir / "eval/vis"));
}

TEST(TrainApps, Bf16CheckpointEvaluatesAndExports) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path(), "  precision: {head: bf16, allow_emulated: true}\n");
  const auto ckpt = (dir / "run/checkpoints/best.pt").string();
  auto r = runCommand(bin("eval_waypoint") + " --checkpoint " + ckpt + " --data " +
                      (fixture::dataDir() / "val_unseen.h5").string() + " --vis 2 --out " +
                      (dir / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::is_empty(dir / "eval/vis"));
  r = runCommand(bin("export_torchscript") + " --checkpoint " + ckpt + " --out " +
                 (dir / "m.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto m = torch::jit::load((dir / "m.pt").string());
  const auto logits = m.forward({torch::randn({12, 1}), torch::rand({12, 128, 4, 4})}).toTensor();
  EXPECT_EQ(logits.scalar_type(), torch::kFloat);  // float in, float out around the bf16 head
  EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{1, 120, 12}));
}

TEST(TrainApps, EveryShippedWaypointConfigResolves) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator("configs/waypoint")) {
    std::vector<std::string> sets{
        "train.train_data=" + (fixture::dataDir() / "train.h5").string(),
        "train.val_data=" + (fixture::dataDir() / "val_unseen.h5").string()};
    if (entry.path().stem() == "turtlebot_mixed")  // its second split is the demo's, absent here
      sets.push_back("train.extra_train_data=[" + (fixture::dataDir() / "train.h5").string() + "]");
    if (entry.path().stem() == "smartway_bf16") {
      // Asks for bf16: refused where it is emulated (the tests pin SMARTWAY_CPU_BF16=0), unless allowed.
      const auto refused = core::Config::fromFile(entry.path().string(), sets);
      EXPECT_THROW(model::WaypointModelConfig::fromConfig(refused.root().section("model")),
                   core::ConfigError);
      sets.push_back("model.precision.allow_emulated=true");
    }
    const auto cfg = core::Config::fromFile(entry.path().string(), sets);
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
                      (fixture::dataDir() / "val_unseen.h5").string() + " --out " +
                      (dir / "e").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = runCommand(bin("train_waypoint") +
                 " --set train.train_data=/nonexistent.h5 --set train.val_data=/x.h5 --out " +
                 (dir / "t").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  smartway::testing::writeText(dir / "junk.pt", "junk");
  r = runCommand(bin("export_torchscript") + " --checkpoint " + (dir / "junk.pt").string() +
                 " --out " + (dir / "m.pt").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(TrainApps, TorchScriptRunsInPythonAndCppLikeTheModel) {
  smartway::testing::TempDir dir;
  trainOnce(dir.path());
  const auto ckpt = dir / "run/checkpoints/best.pt";
  auto r = runCommand(bin("export_torchscript") + " --checkpoint " + ckpt.string() + " --out " +
                      (dir / "model.pt").string());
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
  const std::string script = "import torch\nio = torch.load('" + (dir / "io.pt").string() +
                             "')\n"
                             "m = torch.jit.load('" +
                             (dir / "model.pt").string() +
                             "')\n"
                             "d = (m(io['rgb'], io['depth']) - io['expected']).abs().max().item()\n"
                             "assert d < 1e-5, d\nprint('max diff', d)\n";
  smartway::testing::writeText(dir / "check.py", script);
  r = runCommand(smartway::testing::python() + " " + (dir / "check.py").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// The train_waypoint command line for a 4-epoch run in `dir`/`name` with its feature cache in
// `dir`/`name`_cache (so a kill can also land while the cache is built).
std::string trainCommand(const fs::path& dir, const std::string& name) {
  smartway::testing::writeText(
      dir / (name + ".yaml"),
      "threads: 2\nmodel:\n  rgb_encoder: none\n  fusion: depth_only\n  random_init: true\n"
      "train:\n  train_data: " +
          (fixture::dataDir() / "train.h5").string() +
          "\n  val_data: " + (fixture::dataDir() / "val_unseen.h5").string() +
          "\n  cache_dir: " + (dir / (name + "_cache")).string() +
          "\n  epochs: 4\n  batch_size: 4\n  lr: 1.0e-4\n  seed: 5\n");
  return bin("train_waypoint") + " --config " + (dir / (name + ".yaml")).string() + " --out " +
         (dir / name).string();
}

// metrics.jsonl's records without their wall-clock seconds.
std::vector<nlohmann::json> epochRecords(const fs::path& run) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("seconds");
    out.push_back(j);
  }
  return out;
}

void expectSameCheckpoint(const fs::path& a_path, const fs::path& b_path) {
  const auto a = model::loadCheckpoint(a_path), b = model::loadCheckpoint(b_path);
  EXPECT_EQ(a.epoch, b.epoch) << b_path;
  EXPECT_EQ(a.best_value, b.best_value) << b_path;
  ASSERT_EQ(a.predictor.size(), b.predictor.size());
  for (const auto& [k, v] : a.predictor)
    EXPECT_TRUE(torch::equal(v, b.predictor.at(k))) << k << " in " << b_path;
  ASSERT_FALSE(a.optimizer.empty());
  ASSERT_EQ(a.optimizer.size(),
            b.optimizer.size());  // AdamW's state: step and moments per parameter
  for (const auto& [k, v] : a.optimizer)
    EXPECT_TRUE(torch::equal(v, b.optimizer.at(k))) << "AdamW state " << k << " in " << b_path;
}

TEST(TrainApps, KilledAnywhereItResumesToTheSameBits) {
  smartway::testing::TempDir dir;
  auto r = runCommand(trainCommand(dir.path(), "straight"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Kill points first (each kills the run it is given to, at a moment a timer cannot hit), then
  // timers at random moments; every run but the first resumes.
  const std::string killed = trainCommand(dir.path(), "killed");
  const std::vector<std::string> points = {
      "renamed:best.pt@1",       // epoch 1's checkpoint is best.pt but not yet latest.pt
      "renamed:latest.pt@1",     // epoch 1's checkpoint landed, metrics.jsonl not yet written
      "write:.next.pt@1",        // half of epoch 2's checkpoint is on disk
      "write:metrics.jsonl@1"};  // epoch 2's checkpoint landed, half of metrics.jsonl written
  int kills = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(smartway::testing::runToKillPoint(killed + (i ? " --resume" : ""), dir / "killed.log",
                                                points[i], 300),
              128 + SIGKILL)
        << points[i] << "\n"
        << core::readFile(dir / "killed.log");
    ++kills;
  }
  std::mt19937 rng(17);
  for (int i = 0; i < 3; ++i)
    kills += smartway::testing::killAfter(killed + " --resume", dir / "killed.log",
                                          std::uniform_int_distribution<int>(500, 4000)(rng));
  EXPECT_GE(kills, 5);
  r = runCommand(killed + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expectSameCheckpoint(dir / "straight/checkpoints/latest.pt",
                       dir / "killed/checkpoints/latest.pt");
  expectSameCheckpoint(dir / "straight/checkpoints/best.pt", dir / "killed/checkpoints/best.pt");
  const auto straight = epochRecords(dir / "straight"), resumed = epochRecords(dir / "killed");
  ASSERT_EQ(resumed.size(), 4u);  // each epoch once
  for (size_t e = 0; e < resumed.size(); ++e)
    EXPECT_EQ(resumed[e], straight[e]) << "epoch " << e + 1;
  for (const auto& entry :
       fs::recursive_directory_iterator(dir / "killed"))  // no temporaries left behind
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(TrainApps, AFullDiskStopsTheRunAndKeepsTheLastCheckpoint) {
  smartway::testing::TempDir dir;
  const std::string cmd = trainCommand(dir.path(), "run");
  auto r = runCommand(cmd + " --set train.epochs=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto latest = dir / "run/checkpoints/latest.pt";
  const std::string before = core::readFile(latest),
                    metrics_before = core::readFile(dir / "run/metrics.jsonl");
  // A file-size limit below the checkpoint's size: the next checkpoint cannot be written.
  const auto limit_kb = fs::file_size(latest) / 2048;
  r = runCommand("bash -c 'ulimit -f " + std::to_string(limit_kb) + "; exec " + cmd +
                 " --resume --set train.epochs=2'");  // bash: KiB
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write " + (dir / "run/checkpoints/.next.pt").string()),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_EQ(core::readFile(latest), before);
  EXPECT_EQ(core::readFile(dir / "run/metrics.jsonl"), metrics_before);
  EXPECT_EQ(model::loadCheckpoint(latest).epoch, 1);
  // With room again it goes on; a setting changed part-way is resumed and named.
  r = runCommand(cmd + " --resume --set train.epochs=2 --set train.lr=2e-4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("under other settings; 1 differ (then -> now):\n  train.lr: 0.0001 -> "
                          "0.0002"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(model::loadCheckpoint(latest).epoch, 2);
  EXPECT_EQ(epochRecords(dir / "run").size(), 2u);
}

}  // namespace
}  // namespace smartway::train
