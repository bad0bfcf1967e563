// eval_vln: VLN-CE episodes through the waypoint navigation loop, with the VLN-CE metrics.
//   eval_vln --config configs/vln/demo_oracle.yaml --out runs/vln [--workers N] [--limit N] [--shard i/n]
// writes DIR/episodes.jsonl (one line per episode, appended as it ends; a rerun resumes, and
// refuses to under other settings: DIR/result_settings.json),
// DIR/metrics.json and DIR/table.md (SmartWay's Table I layout), and prints the table.
#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "runs/vln_evaluation.h"

using namespace smartway;

int main(int argc, char** argv) {
  // Flags that change the results are config values, so config.yaml records them.
  const std::vector<core::ConfigFlag> flags{
      {"--workers", "workers", "Episodes in parallel (default: the config's workers)"},
      {"--limit", "episodes.limit", "The first N episodes"},
      {"--shard", "episodes.shard", "Only episodes i, i+n, ... (i/n)"},
      {"--episode-ids", "episodes.ids_file", "A file with one episode id per line"}};
  return core::runApp(
      "eval_vln", "Run VLN-CE episodes with a navigator and report the VLN-CE metrics", argc, argv,
      nullptr,
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("eval_vln needs --out DIR");
        const auto config = runs::VlnEvalConfig::fromConfig(run.root());
        run.finishConfig(runs::vlnResultSettings(config));  // a resume keeps its settings
        const auto summary = runs::runVlnEvaluation(config, run.outDir());
        std::cout << runs::vlnTable(
            {{nav::navigatorTypeName(config.navigator.type), summary.metrics}},
            config.runner.protocol);
        runs::throwIfNothingFinished(summary);  // a script must not report an empty table
        if (summary.num_failed)
          std::cout << summary.num_failed << " episode(s) failed: see episodes.jsonl\n";
        return 0;
      },
      /*out_is_file=*/false, flags);
}
