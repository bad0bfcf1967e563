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
//                      nDTW, SDTW, collision_rate, collisions, steps_taken
//   VlnMetrics         eval_vln's metrics.json: TL, NE, OSR, SR, SPL, nDTW, SDTW, collisions,
//                      collision_count, steps_taken, num_episodes
// A missing key or a wrong type throws nlohmann::json::exception; the readers turn it into an
// InputError naming the file and line (core/jsonl.h). The one exception: a record's steps_taken,
// which records written before it existed lack, reads as kStepsTakenUnrecorded.
#include <nlohmann/json.hpp>

#include "eval/vln_metrics.h"
#include "eval/waypoint_metrics.h"

namespace smartway::eval {

// Each type's keys, listed once: field(key, member) for each, in the order above;
// field(key, member, Presence::kMayBeMissing) for a key older files lack (reading leaves the
// member as it is). to_json and from_json below both walk this list, so the two directions cannot
// drift apart.
enum class Presence { kRequired, kMayBeMissing };
template <class Metrics>
struct JsonFields;

template <>
struct JsonFields<WaypointMetrics> {
  template <class M, class Visit>
  static void visit(M& m, Visit&& field) {
    field("num_delta_abs", m.num_delta_abs);
    field("num_delta", m.num_delta);
    field("open_pct", m.open_pct);
    field("open_occ_pct", m.open_occ_pct);
    field("wayscore", m.wayscore);
    field("pred_distance", m.pred_distance);
    field("chamfer", m.chamfer);
    field("hausdorff", m.hausdorff);
    field("num_samples", m.num_samples);
  }
};

template <>
struct JsonFields<VlnEpisodeMetrics> {
  template <class M, class Visit>
  static void visit(M& m, Visit&& field) {
    field("TL", m.tl);
    field("NE", m.ne);
    field("oracle_success", m.oracle_success);
    field("success", m.success);
    field("SPL", m.spl);
    field("nDTW", m.ndtw);
    field("SDTW", m.sdtw);
    field("collision_rate", m.collision_rate);
    field("collisions", m.collisions);
    field("steps_taken", m.steps_taken, Presence::kMayBeMissing);
  }
};

template <>
struct JsonFields<VlnMetrics> {
  template <class M, class Visit>
  static void visit(M& m, Visit&& field) {
    field("TL", m.tl);
    field("NE", m.ne);
    field("OSR", m.osr);
    field("SR", m.sr);
    field("SPL", m.spl);
    field("nDTW", m.ndtw);
    field("SDTW", m.sdtw);
    field("collisions", m.collisions);
    field("collision_count", m.collision_count);
    field("steps_taken", m.steps_taken);
    field("num_episodes", m.num_episodes);
  }
};

namespace detail {
template <class M>
void fieldsToJson(nlohmann::json& j, const M& m) {
  j = nlohmann::json::object();
  auto write = [&](const char* key, const auto& value, Presence = Presence::kRequired) {
    j[key] = value;
  };
  JsonFields<M>::visit(m, write);
}
template <class M>
void fieldsFromJson(const nlohmann::json& j, M& m) {
  auto read = [&](const char* key, auto& value, Presence presence = Presence::kRequired) {
    if (presence == Presence::kRequired || j.contains(key)) j.at(key).get_to(value);
  };
  JsonFields<M>::visit(m, read);
}
}  // namespace detail

inline void to_json(nlohmann::json& j, const WaypointMetrics& m) { detail::fieldsToJson(j, m); }
inline void from_json(const nlohmann::json& j, WaypointMetrics& m) { detail::fieldsFromJson(j, m); }
inline void to_json(nlohmann::json& j, const VlnEpisodeMetrics& m) { detail::fieldsToJson(j, m); }
inline void from_json(const nlohmann::json& j, VlnEpisodeMetrics& m) {
  detail::fieldsFromJson(j, m);
}
inline void to_json(nlohmann::json& j, const VlnMetrics& m) { detail::fieldsToJson(j, m); }
inline void from_json(const nlohmann::json& j, VlnMetrics& m) { detail::fieldsFromJson(j, m); }

}  // namespace smartway::eval
