// train_waypoint: trains the waypoint predictor head on cached frozen-encoder features.
//   train_waypoint --config configs/waypoint/smartway.yaml --out runs/smartway [--resume]
// Run folder: config.yaml, log.txt, metrics.jsonl, loss.png, checkpoints/{latest,best}.pt.
// Data parallel (c10d Gloo): --nproc N on one machine, or on each of several machines
//   train_waypoint ... --rank R --world W --store tcp://HOST:PORT
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/run.h"
#include "train/trainer.h"

using namespace smartway;

int main(int argc, char** argv) {
  bool resume = false;
  int nproc = 1, rank = -1, world = 1;
  std::string store;
  return core::runApp(
      "train_waypoint", "Train the waypoint predictor", argc, argv,
      [&](core::AppFlags& flags) {
        flags.flag("--resume", resume, "Continue from DIR/checkpoints/latest.pt");
        flags.option("--nproc", nproc, "Data-parallel processes on this machine").range(1, 64);
        flags.option("--rank", rank, "This process's rank (multi-machine launch)");
        flags.option("--world", world, "Number of processes in all (multi-machine launch)")
            .range(1, 4096);
        flags.option("--store", store, "Rendezvous: file:///path or tcp://host:port");
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("train_waypoint needs --out DIR");
        const auto model = model::WaypointModelConfig::fromConfig(run.root().section("model"));
        const auto train = train::TrainConfig::fromConfig(run.root().section("train"));
        run.finishConfig(train::trainResultSettings(resume));  // --resume names what changed
        if (nproc > 1 && rank < 0)  // this process only launches the workers
          return train::launchLocalWorkers(argc, argv, nproc,
                                           (run.outDir() / ".c10d_store").string());
        if (rank >= 0 && store.empty())
          throw core::InputError("--rank needs --store (file:///path or tcp://host:port)");
        const train::Distributed dist =
            rank >= 0 ? train::Distributed(rank, world, store) : train::Distributed();
        const auto history = train::trainWaypointPredictor(
            model, run.config().resolvedYaml("model"), train, run.outDir(), resume, dist);
        if (!history.empty() && dist.leader())
          spdlog::info("done: epoch {} %Open {:.2f} d_C {:.3f}", history.back().epoch,
                       history.back().val.open_pct, history.back().val.chamfer);
        return 0;
      });
}
