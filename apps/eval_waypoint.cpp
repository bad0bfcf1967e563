// eval_waypoint: waypoint metrics (reference.md section 6) of a trained predictor on an HDF5
// split, next to the checkpoint-free baselines, in the layout of SmartWay's Table II.
//   eval_waypoint --checkpoint runs/x/checkpoints/best.pt --data data/waypoints/val_unseen.h5 --out runs/x/eval
// Writes metrics.json (the model: num_delta_abs, num_delta, open_pct, open_occ_pct, wayscore,
// pred_distance, chamfer, hausdorff, num_samples), baselines.json, table.md and vis/*.png.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cstdio>
#include <iostream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "core/run.h"
#include "data/visualize.h"
#include "data/waypoint_store.h"
#include "eval/metrics_json.h"
#include "train/baselines.h"
#include "train/feature_cache.h"
#include "train/trainer.h"

using namespace smartway;

namespace {
std::string tableRow(const std::string& name, const eval::WaypointMetrics& m) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "| %-22s | %6.2f | %6.2f | %7.2f | %7.2f | %6.2f | %5.2f | %5.2f |", name.c_str(),
                m.num_delta_abs, m.num_delta, m.open_pct, m.open_occ_pct, m.wayscore, m.chamfer, m.hausdorff);
  return buf;
}
}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint_path, data_path, cache_dir;
  bool cwp_compat = false;
  int vis = 8;
  return core::runApp(
      "eval_waypoint", "Waypoint metrics of a trained predictor and the baselines", argc, argv,
      [&](CLI::App& cli) {
        cli.add_option("--checkpoint", checkpoint_path, "train_waypoint checkpoint (best.pt / latest.pt)");
        cli.add_option("--data", data_path, "HDF5 split to evaluate")->required();
        cli.add_option("--cache-dir", cache_dir, "Feature cache folder (default: <data folder>/feature_cache)");
        cli.add_flag("--cwp-compat", cwp_compat, "WZ's mirrored prediction positions in the distance metrics");
        cli.add_option("--vis", vis, "Pictures of the first N samples in DIR/vis")->check(CLI::Range(0, 100000));
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("eval_waypoint needs --out DIR");
        run.finishConfig();
        if (!std::filesystem::exists(data_path)) throw core::InputError("data not found: " + data_path);
        const data::WaypointReader reader(data_path);
        std::vector<std::pair<std::string, eval::WaypointMetrics>> rows;
        nlohmann::json model_metrics;
        std::vector<std::vector<std::pair<int, int>>> picks;
        if (!checkpoint_path.empty()) {
          auto model = train::modelFromCheckpoint(train::loadCheckpoint(checkpoint_path));
          const auto& cfg = model->config();
          const auto dir = cache_dir.empty() ? std::filesystem::path(data_path).parent_path() / "feature_cache"
                                             : std::filesystem::path(cache_dir);
          const auto cache = train::ensureFeatureCache(*model, data_path, dir);
          const auto m = train::evaluatePredictor(model->predictor(), cfg.nms, data_path, cache, cwp_compat, 64);
          rows.push_back({cfg.rgb_encoder + " / " + cfg.fusion, m});
          model_metrics = eval::toJson(m);
          // Waypoints of the first samples, for the pictures.
          const train::FeatureCache features(cache);
          torch::NoGradGuard no_grad;
          model->predictor()->eval();
          for (int64_t i = 0; i < std::min<int64_t>(vis, reader.size()); ++i) {
            const auto f = features.read({i}, model->predictor()->options);
            std::vector<std::pair<int, int>> cells;
            for (const auto& w : model->waypoints(model->predict(f)[0])) cells.push_back({w.row, w.column});
            picks.push_back(cells);
          }
        }
        eval::WaypointMetricsAccumulator uniform(cwp_compat), free_space(cwp_compat);
        for (int64_t i = 0; i < reader.size(); ++i) {
          const auto s = reader.read(i);
          eval::WaypointEvalSample e = train::evalSampleOf(s);
          e.nms = train::uniformPriorMap();
          uniform.add(e);
          e.nms = train::freeSpaceMap(s, reader.rig());
          free_space.add(e);
          if (i < vis) {
            const auto cells = i < static_cast<int64_t>(picks.size()) ? picks[i] : eval::candidates(e.nms);
            core::writePng(run.outDir() / "vis" / (s.viewpoint_id + ".png"), data::sampleOverview(s, 6, cells));
          }
        }
        rows.push_back({"baseline: uniform prior", uniform.result()});
        rows.push_back({"baseline: free space", free_space.result()});
        std::string table = "| method                 | |Delta| | Delta  |  %Open  | %Open(occ) | S_way  |  d_C  |  d_H  |\n"
                            "| ---------------------- | ------ | ------ | ------- | ------- | ------ | ----- | ----- |\n";
        for (const auto& [name, m] : rows) table += tableRow(name, m) + "\n";
        std::cout << table;
        core::writeFileAtomic(run.outDir() / "table.md", table);
        if (!model_metrics.is_null()) core::writeJsonAtomic(run.outDir() / "metrics.json", model_metrics);
        core::writeJsonAtomic(run.outDir() / "baselines.json",
                              {{"uniform_prior", eval::toJson(uniform.result())}, {"free_space", eval::toJson(free_space.result())}});
        return 0;
      });
}
