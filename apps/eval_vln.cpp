// eval_vln: VLN-CE episodes through the waypoint navigation loop, with the VLN-CE metrics.
//   eval_vln --config configs/vln/demo_oracle.yaml --out runs/vln [--workers N] [--limit N] [--shard i/n]
// writes DIR/episodes.jsonl (one line per episode, appended as it ends; a rerun resumes),
// DIR/metrics.json and DIR/table.md (SmartWay's Table I layout), and prints the table.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "nav/vln_evaluation.h"

using namespace smartway;

int main(int argc, char** argv) {
  int workers = 0, limit = -1;
  std::string shard, ids;
  return core::runApp(
      "eval_vln", "Run VLN-CE episodes with a navigator and report the VLN-CE metrics", argc, argv,
      [&](CLI::App& cli) {
        cli.add_option("--workers", workers, "Episodes in parallel (default: the config's workers)")->check(CLI::Range(1, 256));
        cli.add_option("--limit", limit, "The first N episodes")->check(CLI::Range(1, 1000000));
        cli.add_option("--shard", shard, "Only episodes i, i+n, ... (i/n)");
        cli.add_option("--episode-ids", ids, "A file with one episode id per line");
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("eval_vln needs --out DIR");
        auto config = nav::VlnEvalConfig::fromConfig(run.root());
        run.finishConfig();
        if (workers > 0) config.workers = workers;
        if (limit > 0) config.subset.limit = limit;
        if (!ids.empty()) config.subset.ids_file = ids;
        if (!shard.empty()) config.subset = nav::parseShard(shard, config.subset);
        const auto summary = nav::runVlnEvaluation(config, run.outDir());
        std::cout << nav::vlnTable({{config.navigator.type, summary.metrics}}, config.runner.protocol);
        if (summary.num_failed) std::cout << summary.num_failed << " episode(s) failed: see episodes.jsonl\n";
        return 0;
      });
}
