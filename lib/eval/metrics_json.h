#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// WaypointMetrics <-> JSON with the keys of metrics.json (eval_waypoint) and metrics.jsonl
// (train_waypoint): num_delta_abs, num_delta, open_pct, open_occ_pct, wayscore, pred_distance,
// chamfer, hausdorff, num_samples.
#include <nlohmann/json.hpp>

#include "eval/waypoint_metrics.h"

namespace smartway::eval {

inline nlohmann::json toJson(const WaypointMetrics& m) {
  return {{"num_delta_abs", m.num_delta_abs},
          {"num_delta", m.num_delta},
          {"open_pct", m.open_pct},
          {"open_occ_pct", m.open_occ_pct},
          {"wayscore", m.wayscore},
          {"pred_distance", m.pred_distance},
          {"chamfer", m.chamfer},
          {"hausdorff", m.hausdorff},
          {"num_samples", m.num_samples}};
}

inline WaypointMetrics metricsFromJson(const nlohmann::json& j) {
  WaypointMetrics m;
  m.num_delta_abs = j.at("num_delta_abs"), m.num_delta = j.at("num_delta"),
  m.open_pct = j.at("open_pct");
  m.open_occ_pct = j.at("open_occ_pct"), m.wayscore = j.at("wayscore"),
  m.pred_distance = j.at("pred_distance");
  m.chamfer = j.at("chamfer"), m.hausdorff = j.at("hausdorff"), m.num_samples = j.at("num_samples");
  return m;
}

}  // namespace smartway::eval
