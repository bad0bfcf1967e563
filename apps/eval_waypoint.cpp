// eval_waypoint: waypoint metrics (docs/reference.md section 6) of a trained predictor on an HDF5
// split, next to the checkpoint-free baselines, in the layout of SmartWay's Table II.
//   eval_waypoint --checkpoint runs/x/checkpoints/best.pt --data data/waypoints/val_unseen.h5 --out runs/x/eval
// Writes metrics.json (the model: num_delta_abs, num_delta, open_pct, open_occ_pct, wayscore,
// pred_distance, chamfer, hausdorff, num_samples, protocol, camera_rig), baselines.json,
// table.md and vis/*.png. Data of another camera rig than
// training's goes through the checkpoint's model.input_adapter (model::adaptRig).
#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "model/checkpoint.h"
#include "train/evaluation.h"

using namespace smartway;

int main(int argc, char** argv) {
  // Every input of the evaluation is a config value, so config.yaml records the whole run.
  const std::vector<core::ConfigFlag> flags{
      {"--checkpoint", "checkpoint",
       "train_waypoint checkpoint (best.pt / latest.pt); none: the baselines only"},
      {"--data", "data", "HDF5 split to evaluate"},
      {"--cache-dir", "cache_dir", "Feature cache folder (default: <data folder>/feature_cache)"},
      {"--cwp-compat", "cwp_compat",
       "WZ's whole evaluation protocol: its NMS, ground-truth list, mirrored positions and S_way",
       true},
      {"--vis", "vis", "Pictures of the first N samples in DIR/vis"}};
  return core::runApp(
      "eval_waypoint", "Waypoint metrics of a trained predictor and the baselines", argc, argv,
      nullptr,
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("eval_waypoint needs --out DIR");
        const auto root = run.root();
        model::rejectRetiredRigFlag(root);
        train::WaypointEvalRequest request;
        request.checkpoint = root.getString("checkpoint", "");
        request.data = root.requireString("data");
        request.cache_dir = root.getString("cache_dir", "");
        request.protocol = root.getBool("cwp_compat", false) ? train::EvalProtocol::kCwpCompat
                                                             : train::EvalProtocol::kDefault;
        request.vis = root.getInt("vis", request.vis, core::Bounds::between(0, 100000));
        request.precision = model::precisionOverride(root);
        run.finishConfig();
        std::cout << train::waypointTable(train::evaluateWaypointRun(request, run.outDir()));
        return 0;
      },
      /*out_is_file=*/false, flags);
}
