// train_waypoint: trains the waypoint predictor head on cached frozen-encoder features.
//   train_waypoint --config configs/waypoint/smartway.yaml --out runs/smartway [--resume]
// Run folder: config.yaml, log.txt, metrics.jsonl, loss.png, checkpoints/{latest,best}.pt.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/run.h"
#include "train/trainer.h"

using namespace smartway;

int main(int argc, char** argv) {
  bool resume = false;
  return core::runApp(
      "train_waypoint", "Train the waypoint predictor", argc, argv,
      [&](CLI::App& cli) { cli.add_flag("--resume", resume, "Continue from DIR/checkpoints/latest.pt"); },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("train_waypoint needs --out DIR");
        const auto model = model::WaypointModelConfig::fromConfig(run.root().section("model"));
        const auto train = train::TrainConfig::fromConfig(run.root().section("train"));
        run.finishConfig();
        const auto history = train::trainWaypointPredictor(model, run.config().resolvedYaml("model"), train,
                                                           run.outDir(), resume);
        if (!history.empty())
          spdlog::info("done: epoch {} %Open {:.2f} d_C {:.3f}", history.back().epoch, history.back().val.open_pct,
                       history.back().val.chamfer);
        return 0;
      });
}
