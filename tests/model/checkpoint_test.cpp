#include "model/checkpoint.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "model/weights.h"
#include "testing/support.h"

namespace smartway::model {
namespace {
namespace fs = std::filesystem;

WaypointModelConfig depthOnly() {
  const auto cfg =
      core::Config::fromString("rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n");
  return WaypointModelConfig::fromConfig(cfg.root());
}

// A camera preset of configs/camera/.
core::CameraRigConfig rigPreset(const std::string& name) {
  return core::CameraRigConfig::fromConfig(
      core::Config::fromFile("configs/camera/" + name + ".yaml").root());
}

TEST(Checkpoint, RoundTripRebuildsTheTrainedModel) {
  smartway::testing::TempDir dir;
  auto trained = buildSeededModel(depthOnly(), 7);
  for (auto& p : trained->predictor()->parameters()) p.data().uniform_(-0.1, 0.1);
  Checkpoint c{"rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n",
               4,
               stateDict(*trained->predictor()),
               {{"head.weight/step", torch::tensor(int64_t{12})},
                {"head.weight/exp_avg", torch::randn({2, 3})}},
               encoderWeightsHash(*trained),
               "{}",
               1.5,
               7};
  saveCheckpoint(dir / "c.pt", c);
  const auto back = loadCheckpoint(dir / "c.pt");
  EXPECT_EQ(back.epoch, 4);
  EXPECT_EQ(back.format_version, 2);
  ASSERT_EQ(back.optimizer.size(), 2u);
  for (const auto& [k, v] : c.optimizer) EXPECT_TRUE(torch::equal(back.optimizer.at(k), v)) << k;
  // Python reads it too (full unpickling: pickle_save tags its typed dicts, see weights_test).
  const auto py = smartway::testing::runCommand(
      smartway::testing::python() + " -c \"import torch; c = torch.load('" +
      (dir / "c.pt").string() +
      "'); assert c['format'] == 'smartway.waypoint_checkpoint.v2'; assert "
      "c['optimizer']['head.weight/step'].item() == 12; "
      "print(c['epoch'], sorted(c['optimizer']))\"");
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_NE(py.output.find("4 ['head.weight/exp_avg', 'head.weight/step']"), std::string::npos)
      << py.output;
  EXPECT_EQ(back.best_value, 1.5);
  auto model = modelFromCheckpoint(back);
  const ViewFeatures f{torch::Tensor(), torch::randn({12, 128, 4, 4})};
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(model->predict(f), trained->predict(f)));
  // Re-seeded random encoders hash the same; other seeds do not, and are refused.
  c.seed = 8;
  saveCheckpoint(dir / "other_seed.pt", c);
  EXPECT_THROW(modelFromCheckpoint(loadCheckpoint(dir / "other_seed.pt")), core::InputError);
}

// An evaluation's `precision` section runs the same checkpoint at another precision: the encoder
// hash is taken before the cast, so bf16 is the same model; int8 needs a DINOv2 encoder.
TEST(Checkpoint, AnEvaluationsPrecisionReplacesTheCheckpoints) {
  smartway::testing::TempDir dir;
  const std::string yaml =
      "rgb_encoder: dinov2_vits14_reg\nfusion: cross_attention\nrandom_init: true\nprecision: "
      "{rgb: fp32}\n";
  const auto cfg = core::Config::fromString(yaml);
  auto trained = buildSeededModel(WaypointModelConfig::fromConfig(cfg.root()), 3);
  saveCheckpoint(
      dir / "c.pt",
      {yaml, 1, stateDict(*trained->predictor()), {}, encoderWeightsHash(*trained), "{}", 0, 3});
  const auto back = loadCheckpoint(dir / "c.pt");
  EXPECT_EQ(modelFromCheckpoint(back)->config().precision.rgb, Precision::kFp32);
  EXPECT_FALSE(
      precisionOverride(core::Config::fromString("checkpoint: c.pt\n").root()).has_value());
  const auto int8 = precisionOverride(
      core::Config::fromString("precision: {rgb: int8, allow_emulated: true}\n").root());
  ASSERT_TRUE(int8.has_value());
  const auto quantized = modelFromCheckpoint(back, int8);
  EXPECT_EQ(quantized->config().precision.rgb, Precision::kInt8);
  EXPECT_EQ(quantized->encoderHash(), trained->encoderHash());
  auto bf16 = *int8;
  bf16.rgb = Precision::kBf16;
  EXPECT_EQ(modelFromCheckpoint(back, bf16)->encoderHash(), trained->encoderHash());
  // int8 on a depth-only checkpoint: refused, naming why.
  const std::string depth_yaml = "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n";
  auto depth = buildSeededModel(depthOnly(), 1);
  saveCheckpoint(
      dir / "d.pt",
      {depth_yaml, 1, stateDict(*depth->predictor()), {}, encoderWeightsHash(*depth), "{}", 0, 1});
  try {
    modelFromCheckpoint(loadCheckpoint(dir / "d.pt"), int8);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("int8"), std::string::npos) << e.what();
  }
  const auto resnet =
      core::Config::fromString("rgb_encoder: resnet50\nfusion: cwp\nprecision: {rgb: int8}\n");
  EXPECT_THROW(WaypointModelConfig::fromConfig(resnet.root()), core::ConfigError);
}

// What eval_waypoint, eval_vln and navigate_step start from: the trained model, adapted to the
// rig they run on, and the same refusal for a rig the adapter cannot take.
TEST(Checkpoint, LoadModelForRigGivesTheTrainedModelAdaptedToTheRig) {
  smartway::testing::TempDir dir;
  auto config = depthOnly();
  config.input_adapter = InputAdapter::kExact;
  auto trained = buildSeededModel(config, 7);
  for (auto& p : trained->predictor()->parameters()) p.data().uniform_(-0.1, 0.1);
  const auto habitat = rigPreset("r2r_habitat");
  const auto turtle = rigPreset("turtlebot4_oakd_pro");
  Checkpoint c;
  c.model_yaml = "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\ninput_adapter: exact\n";
  c.predictor = stateDict(*trained->predictor());
  c.encoder_hash = encoderWeightsHash(*trained);
  c.metrics_json = "{}";
  c.seed = 7;
  c.camera_rig = habitat.toJson();
  saveCheckpoint(dir / "c.pt", c);
  const auto deployed = loadModelForRig(dir / "c.pt", std::nullopt, habitat);
  EXPECT_FALSE(deployed.adapted.rig_changed || deployed.adapted.resize);
  EXPECT_EQ(deployed.adapted.training_rig, habitat.toJson());
  const ViewFeatures f{torch::Tensor(), torch::randn({12, 128, 4, 4})};
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(deployed.model->predict(f), trained->predict(f)));
  EXPECT_THROW(loadModelForRig(dir / "c.pt", std::nullopt, turtle), core::InputError);
  EXPECT_THROW(loadModelForRig(dir / "missing.pt", std::nullopt, habitat), core::InputError);
}

// Running a model (loadModelForRig, the export) skips the AdamW state: its records are never
// read, so even a corrupt one loads there, while resuming (kRead) refuses it by its CRC.
TEST(Checkpoint, RunningAModelNeverReadsTheOptimizerState) {
  smartway::testing::TempDir dir;
  auto trained = buildSeededModel(depthOnly(), 7);
  Checkpoint c;
  c.model_yaml = "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n";
  c.predictor = stateDict(*trained->predictor());
  c.optimizer = {{"head.weight/exp_avg", torch::full({4096}, 3.25f)}};
  c.encoder_hash = encoderWeightsHash(*trained);
  c.metrics_json = "{}";
  c.seed = 7;
  saveCheckpoint(dir / "c.pt", c);
  std::string bytes = core::readFile(dir / "c.pt");
  const float value = 3.25f;
  const std::string pattern = std::string(reinterpret_cast<const char*>(&value), 4);
  std::string run;
  for (int i = 0; i < 1024; ++i) run += pattern;
  const size_t at = bytes.find(run);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 9] ^= 0x40;
  smartway::testing::writeText(dir / "c.pt", bytes);
  const auto skipped = loadCheckpoint(dir / "c.pt", OptimizerState::kSkip);
  EXPECT_TRUE(skipped.optimizer.empty());
  ASSERT_EQ(skipped.predictor.size(), c.predictor.size());
  for (const auto& [k, v] : c.predictor) EXPECT_TRUE(torch::equal(skipped.predictor.at(k), v)) << k;
  EXPECT_NO_THROW(loadModelForRig(dir / "c.pt", std::nullopt, rigPreset("r2r_habitat")));
  try {
    loadCheckpoint(dir / "c.pt");
    ADD_FAILURE() << "a corrupt optimizer record loaded";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fails its CRC"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, JunkAndOtherArchitecturesAreRejected) {
  smartway::testing::TempDir dir;
  auto trained = buildSeededModel(depthOnly(), 7);
  WaypointPredictor other(PredictorOptions().fusion(Fusion::kCrossAttention).rgb_feature_dim(384));
  EXPECT_THROW(loadStateDict(*other, stateDict(*trained->predictor())), core::InputError);
  smartway::testing::writeText(dir / "junk.pt", "junk");
  EXPECT_THROW(loadCheckpoint(dir / "junk.pt"), core::InputError);
  EXPECT_THROW(loadCheckpoint(dir / "missing.pt"), core::InputError);
}

TEST(Checkpoint, AnotherRigIsRefusedByExactAndResizedByResize) {
  auto exact_config = depthOnly();
  exact_config.input_adapter = InputAdapter::kExact;
  auto exact = buildSeededModel(exact_config, 7);
  auto model = buildSeededModel(depthOnly(), 7);  // input_adapter: resize, the default
  const auto habitat = rigPreset("r2r_habitat");
  const auto turtle = rigPreset("turtlebot4_oakd_pro");
  Checkpoint c;
  c.camera_rig = habitat.toJson();
  const auto same = adaptRig(*exact, c, habitat);
  EXPECT_FALSE(same.rig_changed || same.resize);
  try {
    adaptRig(*exact, c, turtle);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("input_adapter"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(turtle.name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(habitat.name), std::string::npos) << e.what();
  }
  const auto across = adaptRig(*model, c, turtle);
  EXPECT_TRUE(across.rig_changed);
  EXPECT_TRUE(across.resize);  // 256 x 160 depth does not give the 4 x 4 grid
  EXPECT_EQ(across.training_rig, habitat.toJson());
  EXPECT_NE(across.describe(turtle).find("resizes"), std::string::npos);
  Checkpoint old;  // no recorded rig: judged by sizes alone
  EXPECT_THROW(adaptRig(*exact, old, turtle), core::InputError);
  EXPECT_FALSE(adaptRig(*exact, old, habitat).rig_changed);
  EXPECT_TRUE(adaptRig(*model, old, turtle).resize);
  c.camera_rig =
      turtle.toJson();  // a robot-matched checkpoint on its own rig: resized, not changed
  const auto own = adaptRig(*model, c, turtle);
  EXPECT_FALSE(own.rig_changed);
  EXPECT_TRUE(own.resize);
}

// A checkpoint trained on two rigs (train.extra_train_data) changes rig for neither of them.
TEST(Checkpoint, EveryTrainingRigOfAMixedCheckpointCountsAsItsOwn) {
  auto exact_config = depthOnly();
  exact_config.input_adapter = InputAdapter::kExact;
  auto model = buildSeededModel(exact_config, 7);
  const auto habitat = rigPreset("r2r_habitat");
  auto turtle = rigPreset("turtlebot4_oakd_pro");
  turtle.depth.height = 256;  // exact takes only the encoders' sizes
  Checkpoint c;
  c.camera_rig = "[" + habitat.toJson() + ", " + turtle.toJson() + "]";
  ASSERT_EQ(trainingRigs(c).size(), 2u);
  EXPECT_FALSE(adaptRig(*model, c, habitat).rig_changed);
  EXPECT_FALSE(adaptRig(*model, c, turtle).rig_changed);
  auto other = habitat;
  other.camera_height_m = 0.9;
  try {
    adaptRig(*model, c, other);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(" and "), std::string::npos)
        << e.what();  // both training rigs named
  }
}

TEST(Checkpoint, TheRetiredAllowRigChangeFlagSaysWhereTheRuleWent) {
  const auto cfg = core::Config::fromString("eval: {allow_rig_change: true}\n");
  try {
    rejectRetiredRigFlag(cfg.root());
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("model.input_adapter"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(rejectRetiredRigFlag(core::Config::fromString("threads: 1\n").root()));
}

// A format-v1 file (an older SmartWay's; its optimizer state a TorchScript archive) still loads
// for evaluation and export, without the optimizer state (the trainer refuses to resume it).
TEST(Checkpoint, AFormatV1FileLoadsWithoutItsOptimizerState) {
  const Checkpoint c =
      parseCheckpoint(smartway::testing::checkpointFuzzInput("checkpoint_v1.pt"), "v1.pt");
  EXPECT_EQ(c.format_version, 1);
  EXPECT_EQ(c.epoch, 3);
  EXPECT_TRUE(c.optimizer.empty());
  EXPECT_EQ(c.predictor.size(), 2u);
}

// Every committed input of the checkpoint fuzzer, read as the harness reads it (its first byte
// picks the parser): each loads or is refused as bad input, never anything else (under the
// sanitizers in scripts/test.sh's second stage, that includes no bad read).
TEST(Checkpoint, EveryFuzzCorpusFileLoadsOrIsRefusedAsBadInput) {
  int refused = 0, files = 0;
  for (const auto& entry : fs::directory_iterator(smartway::testing::fuzzCorpus("checkpoint"))) {
    const std::string input = core::readFile(entry.path());
    ASSERT_FALSE(input.empty()) << entry.path();
    ++files;
    try {
      if (input[0] & 1) {
        parseCheckpoint(input.substr(1), entry.path().filename());
      } else {
        parseTensorDict(input.substr(1), entry.path().filename());
      }
    } catch (const core::InputError&) {
      ++refused;
    }
  }
  EXPECT_GE(files, 15);
  // All but the seeds: checkpoint.pt, checkpoint_v1.pt, tensor_dict.pt, python_tensor_dict.pt.
  EXPECT_EQ(refused, files - 4);
}

}  // namespace
}  // namespace smartway::model
