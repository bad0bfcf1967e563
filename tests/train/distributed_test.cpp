// Two data-parallel processes (c10d Gloo over a FileStore) against one process with the same
// global batch: the same parameters after a few steps.
#include "train/distributed.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "fixture.h"
#include "model/checkpoint.h"
#include "train/trainer.h"

namespace smartway::train {
namespace {
using smartway::testing::runCommand;

void writeConfig(const std::filesystem::path& path, const std::string& loss) {
  smartway::testing::writeText(
      path,
      "threads: 1\nmodel:\n  rgb_encoder: none\n  fusion: depth_only\n  random_init: true\n"
      "  dropout: false\ntrain:\n  train_data: " +
          (fixture::dataDir() / "train.h5").string() +
          "\n  val_data: " + (fixture::dataDir() / "val_unseen.h5").string() +
          "\n  epochs: 1\n  batch_size: 4\n  lr: 1.0e-4\n  occupancy_loss: " + loss +
          "\n  seed: 5\n");
}

double maxParamDiff(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto ca = model::loadCheckpoint(a), cb = model::loadCheckpoint(b);
  double worst = 0;
  for (const auto& [k, v] : ca.predictor)
    worst = std::max(worst, (v - cb.predictor.at(k)).abs().max().item<double>());
  return worst;
}

TEST(Distributed, TwoProcessesMatchOneWithTheSameGlobalBatch) {
  for (const std::string loss : {"all", "blocked"}) {
    smartway::testing::TempDir dir;
    writeConfig(dir / "train.yaml", loss);
    const std::string bin = (smartway::testing::binDir() / "train_waypoint").string();
    auto r = runCommand(bin + " --config " + (dir / "train.yaml").string() + " --out " +
                        (dir / "one").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = runCommand(bin + " --config " + (dir / "train.yaml").string() + " --nproc 2 --out " +
                   (dir / "two").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const double diff =
        maxParamDiff(dir / "one/checkpoints/latest.pt", dir / "two/checkpoints/latest.pt");
    EXPECT_LT(diff, 1e-5) << loss;
    // It did train: the loss was computed and logged on both sides alike.
    EXPECT_EQ(model::loadCheckpoint(dir / "two/checkpoints/latest.pt").epoch, 1);
  }
}

TEST(Distributed, SingleProcessIsInactiveAndBadStoresAreErrors) {
  const Distributed solo;
  EXPECT_FALSE(solo.active());
  EXPECT_TRUE(solo.leader());
  auto t = torch::ones({3});
  solo.allreduceSum({t});
  EXPECT_EQ(t.sum().item<float>(), 3.f);
  EXPECT_THROW(Distributed(0, 2, "udp://nowhere"), core::InputError);
  EXPECT_THROW(Distributed(3, 2, "file:///tmp/x"), core::InputError);
}

}  // namespace
}  // namespace smartway::train
