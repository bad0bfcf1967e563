// eval_waypoint: waypoint metrics (reference.md section 6) of a trained predictor on an HDF5
// split, next to the checkpoint-free baselines, in the layout of SmartWay's Table II.
//   eval_waypoint --checkpoint runs/x/checkpoints/best.pt --data data/waypoints/val_unseen.h5 --out runs/x/eval
// Writes metrics.json (the model: num_delta_abs, num_delta, open_pct, open_occ_pct, wayscore,
// pred_distance, chamfer, hausdorff, num_samples, protocol, camera_rig), baselines.json,
// table.md and vis/*.png. Data of another camera rig than
// training's goes through the checkpoint's model.input_adapter (model::adaptRig).
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "model/checkpoint.h"
#include "train/evaluation.h"

using namespace smartway;

int main(int argc, char** argv) {
  train::WaypointEvalRequest request;
  std::string checkpoint, data, cache_dir;
  bool cwp_compat = false;
  return core::runApp(
      "eval_waypoint", "Waypoint metrics of a trained predictor and the baselines", argc, argv,
      [&](CLI::App& cli) {
        cli.add_option("--checkpoint", checkpoint, "train_waypoint checkpoint (best.pt / latest.pt)");
        cli.add_option("--data", data, "HDF5 split to evaluate")->required();
        cli.add_option("--cache-dir", cache_dir, "Feature cache folder (default: <data folder>/feature_cache)");
        cli.add_flag("--cwp-compat", cwp_compat,
                     "WZ's whole evaluation protocol: its NMS, ground-truth list, mirrored positions and S_way");
        cli.add_option("--vis", request.vis, "Pictures of the first N samples in DIR/vis")->check(CLI::Range(0, 100000));
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("eval_waypoint needs --out DIR");
        model::rejectRetiredRigFlag(run.root());
        run.finishConfig();
        request.checkpoint = checkpoint, request.data = data, request.cache_dir = cache_dir;
        request.protocol = cwp_compat ? train::EvalProtocol::kCwpCompat : train::EvalProtocol::kDefault;
        std::cout << train::waypointTable(train::evaluateWaypointRun(request, run.outDir()));
        return 0;
      });
}
