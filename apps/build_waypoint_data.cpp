// build_waypoint_data: scenes -> navigation graphs -> panoramas -> CWP/SmartWay targets -> HDF5.
//   build_waypoint_data --config configs/data/synthetic.yaml --out data/waypoints
// writes DIR/train.h5, DIR/val_seen.h5, DIR/val_unseen.h5 (schema: README), DIR/scenes/,
// DIR/graphs/, DIR/shards/ (per-scene pieces; a re-run resumes from them, and refuses to under
// other settings: DIR/result_settings.json), DIR/metrics.json.
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/json_io.h"
#include "core/run.h"
#include "data/dataset_builder.h"
#include "sim/navmesh.h"

using namespace smartway;

int main(int argc, char** argv) {
  return core::runApp(
      "build_waypoint_data", "Build the waypoint predictor's HDF5 datasets", argc, argv, nullptr,
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("build_waypoint_data needs --out DIR");
        const auto config = data::DatasetConfig::fromConfig(run.root());
        run.finishConfig(data::datasetResultSettings(config));  // a resume keeps its settings
        const auto stats = data::buildWaypointDataset(config, run.outDir(), run.threads());
        nlohmann::json metrics = {
            {"scenes_built", stats.scenes},
            {"scenes_resumed", stats.scenes_skipped},
            {"viewpoints", stats.viewpoints},
            {"samples_kept", stats.kept},
            {"dropped_no_target", stats.dropped_no_target},
            {"dropped_low_peak", stats.dropped_low_peak},
            {"samples_per_split", stats.samples_per_split},
            {"graph",
             {{"viewpoints", stats.graph_viewpoints},
              {"edges", stats.graph_edges},
              {"mean_degree", stats.graph_mean_degree}}},
            {"waypoints_per_viewpoint", stats.waypoints_per_viewpoint},
            {"seconds", stats.seconds},
            {"viewpoints_per_second", stats.seconds > 0 ? stats.viewpoints / stats.seconds : 0.0}};
        // Which navmesh each listed scene's targets came from: the file beside it, or built.
        metrics["navmesh"] = nlohmann::json::object();
        for (const auto& [scan, file] : data::listedSceneNavMeshFiles(config))
          metrics["navmesh"][scan] = sim::navMeshOrigin(file);
        core::writeJsonAtomic(run.outDir() / "metrics.json", metrics);
        for (const auto& [split, n] : stats.samples_per_split)
          spdlog::info("{}: {} samples, {:.2f} ground-truth waypoints per viewpoint", split, n,
                       stats.waypoints_per_viewpoint.at(split));
        spdlog::info("graphs: {} viewpoints, mean degree {:.2f}", stats.graph_viewpoints,
                     stats.graph_mean_degree);
        return 0;
      });
}
