#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// The one JSON mapping of each metrics type (nlohmann's to_json / from_json, found by ADL, so
// `nlohmann::json j = metrics;` and `j.get<VlnEpisodeMetrics>()` work everywhere):
//   WaypointMetrics    eval_waypoint's metrics.json, train_waypoint's metrics.jsonl: num_delta_abs,
//                      num_delta, open_pct, open_occ_pct, wayscore, pred_distance, chamfer,
//                      hausdorff, num_samples
//   VlnEpisodeMetrics  an episodes.jsonl record's "metrics": TL, NE, oracle_success, success, SPL,
//                      nDTW, SDTW, collision_rate, collisions
//   VlnMetrics         eval_vln's metrics.json: TL, NE, OSR, SR, SPL, nDTW, SDTW, collisions,
//                      collision_count, num_episodes
// A missing key or a wrong type throws nlohmann::json::exception; the readers turn it into an
// InputError naming the file and line (core/jsonl.h).
#include <nlohmann/json.hpp>

#include "eval/vln_metrics.h"
#include "eval/waypoint_metrics.h"

namespace smartway::eval {

inline void to_json(nlohmann::json& j, const WaypointMetrics& m) {
  j = {{"num_delta_abs", m.num_delta_abs},
       {"num_delta", m.num_delta},
       {"open_pct", m.open_pct},
       {"open_occ_pct", m.open_occ_pct},
       {"wayscore", m.wayscore},
       {"pred_distance", m.pred_distance},
       {"chamfer", m.chamfer},
       {"hausdorff", m.hausdorff},
       {"num_samples", m.num_samples}};
}

inline void from_json(const nlohmann::json& j, WaypointMetrics& m) {
  j.at("num_delta_abs").get_to(m.num_delta_abs);
  j.at("num_delta").get_to(m.num_delta);
  j.at("open_pct").get_to(m.open_pct);
  j.at("open_occ_pct").get_to(m.open_occ_pct);
  j.at("wayscore").get_to(m.wayscore);
  j.at("pred_distance").get_to(m.pred_distance);
  j.at("chamfer").get_to(m.chamfer);
  j.at("hausdorff").get_to(m.hausdorff);
  j.at("num_samples").get_to(m.num_samples);
}

inline void to_json(nlohmann::json& j, const VlnEpisodeMetrics& m) {
  j = {{"TL", m.tl},
       {"NE", m.ne},
       {"oracle_success", m.oracle_success},
       {"success", m.success},
       {"SPL", m.spl},
       {"nDTW", m.ndtw},
       {"SDTW", m.sdtw},
       {"collision_rate", m.collision_rate},
       {"collisions", m.collisions}};
}

inline void from_json(const nlohmann::json& j, VlnEpisodeMetrics& m) {
  j.at("TL").get_to(m.tl);
  j.at("NE").get_to(m.ne);
  j.at("oracle_success").get_to(m.oracle_success);
  j.at("success").get_to(m.success);
  j.at("SPL").get_to(m.spl);
  j.at("nDTW").get_to(m.ndtw);
  j.at("SDTW").get_to(m.sdtw);
  j.at("collision_rate").get_to(m.collision_rate);
  j.at("collisions").get_to(m.collisions);
}

inline void to_json(nlohmann::json& j, const VlnMetrics& m) {
  j = {{"TL", m.tl},
       {"NE", m.ne},
       {"OSR", m.osr},
       {"SR", m.sr},
       {"SPL", m.spl},
       {"nDTW", m.ndtw},
       {"SDTW", m.sdtw},
       {"collisions", m.collisions},
       {"collision_count", m.collision_count},
       {"num_episodes", m.num_episodes}};
}

inline void from_json(const nlohmann::json& j, VlnMetrics& m) {
  j.at("TL").get_to(m.tl);
  j.at("NE").get_to(m.ne);
  j.at("OSR").get_to(m.osr);
  j.at("SR").get_to(m.sr);
  j.at("SPL").get_to(m.spl);
  j.at("nDTW").get_to(m.ndtw);
  j.at("SDTW").get_to(m.sdtw);
  j.at("collisions").get_to(m.collisions);
  j.at("collision_count").get_to(m.collision_count);
  j.at("num_episodes").get_to(m.num_episodes);
}

}  // namespace smartway::eval
