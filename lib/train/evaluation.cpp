#include "train/evaluation.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cstdio>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "data/baselines.h"
#include "data/targets.h"
#include "data/visualize.h"
#include "data/waypoint_store.h"
#include "eval/metrics_json.h"
#include "model/checkpoint.h"
#include "model/nms.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace fs = std::filesystem;

fs::path defaultFeatureCacheDir(const fs::path& dataset) {
  return dataset.parent_path() / "feature_cache";
}

const char* protocolName(EvalProtocol p) {
  return p == EvalProtocol::kCwpCompat ? "cwp_compat" : "default";
}

model::NmsOptions protocolNms(model::NmsOptions nms, EvalProtocol protocol) {
  nms.cwp_compat = protocol == EvalProtocol::kCwpCompat;
  return nms;
}

eval::WaypointEvalSample evalSampleOf(const data::WaypointSample& s, EvalProtocol protocol) {
  eval::WaypointEvalSample e;
  e.target = s.target;
  e.obstacle = s.obstacle;
  e.occupancy = s.occupancy;
  e.source = s.position;
  e.yaw = s.yaw;
  e.neighbours = protocol == EvalProtocol::kCwpCompat
                     ? data::cwpGroundTruthNeighbours(s.position, s.yaw, s.neighbours)
                     : s.neighbours;
  return e;
}

TargetBatch readTargetBatch(const data::WaypointReader& reader, const std::vector<int64_t>& idx,
                            bool for_eval, EvalProtocol protocol) {
  const int64_t b = static_cast<int64_t>(idx.size());
  TargetBatch out{torch::empty({b, 120, 12}), torch::empty({b, 120, 12}), {}};
  for (int64_t k = 0; k < b; ++k) {
    const auto s = reader.read(idx[k], /*with_images=*/false);
    std::copy(s.target.begin(), s.target.end(), out.target[k].data_ptr<float>());
    float* occ = out.occupancy[k].data_ptr<float>();
    for (int c = 0; c < core::kCells; ++c) occ[c] = s.occupancy[c];
    if (for_eval) out.eval.push_back(evalSampleOf(s, protocol));
  }
  return out;
}

PredictorEvalResult evaluatePredictor(model::WaypointPredictor& predictor, const fs::path& dataset,
                                      const fs::path& cache_path, const PredictorEvalOptions& o) {
  const data::WaypointReader reader(dataset);
  const FeatureCache cache(cache_path);
  if (cache.size() != reader.size())
    throw core::InputError("feature cache " + cache_path.string() + " does not match " +
                           dataset.string());
  torch::NoGradGuard no_grad;
  predictor->eval();
  const bool compat = o.protocol == EvalProtocol::kCwpCompat;
  const auto nms = protocolNms(o.nms, o.protocol);
  eval::WaypointMetricsAccumulator acc(compat);
  PredictorEvalResult result;
  double loss_sum = 0;
  const int64_t batch = std::max(1, o.batch_size);
  for (int64_t start = 0; start < reader.size(); start += batch) {
    std::vector<int64_t> idx;
    for (int64_t i = start; i < std::min<int64_t>(reader.size(), start + batch); ++i)
      idx.push_back(i);
    const auto feats = cache.read(idx, predictor->options);
    auto targets = readTargetBatch(reader, idx, /*with_eval_samples=*/true, o.protocol);
    const auto logits = model::predictLogits(predictor, feats, o.head);
    if (o.loss)
      loss_sum +=
          waypointLoss(logits, targets.target, targets.occupancy, *o.loss).total.item<double>() *
          idx.size();
    for (size_t k = 0; k < idx.size(); ++k) {
      const auto map = model::nmsMap(logits[static_cast<int64_t>(k)], nms).contiguous();
      auto& sample = targets.eval[k];
      std::copy(map.data_ptr<float>(), map.data_ptr<float>() + core::kCells, sample.nms.begin());
      acc.add(sample);
      if (idx[k] < o.keep_candidates) result.candidates.push_back(eval::candidates(sample.nms));
    }
  }
  result.metrics = acc.result();
  result.mean_loss = reader.size() ? loss_sum / reader.size() : 0.0;
  return result;
}

std::string waypointTable(const std::vector<WaypointEvalRow>& rows) {
  std::string table =
      "| method                 | |Delta| | Delta  |  %Open  | %Open(occ) | S_way  |  d_C  |  d_H  "
      "|\n"
      "| ---------------------- | ------ | ------ | ------- | ------- | ------ | ----- | ----- |\n";
  for (const auto& [name, m] : rows) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "| %-22s | %6.2f | %6.2f | %7.2f | %7.2f | %6.2f | %5.2f | %5.2f |\n",
                  name.c_str(), m.num_delta_abs, m.num_delta, m.open_pct, m.open_occ_pct,
                  m.wayscore, m.chamfer, m.hausdorff);
    table += buf;
  }
  return table;
}

std::vector<WaypointEvalRow> evaluateWaypointRun(const WaypointEvalRequest& r,
                                                 const fs::path& out_dir) {
  if (!fs::exists(r.data)) throw core::InputError("data not found: " + r.data.string());
  const data::WaypointReader reader(r.data);
  std::vector<WaypointEvalRow> rows;
  std::vector<std::vector<std::pair<int, int>>> picks;
  if (!r.checkpoint.empty()) {
    const auto [model, adapted] = model::loadModelForRig(r.checkpoint, r.precision, reader.rig());
    const auto& cfg = model->config();
    if (const auto what = adapted.describe(reader.rig()); !what.empty())
      spdlog::warn("eval_waypoint: {}", what);
    const auto cache = ensureFeatureCache(
        *model, r.data, r.cache_dir.empty() ? defaultFeatureCacheDir(r.data) : r.cache_dir);
    PredictorEvalOptions o;
    o.nms = cfg.nms;
    o.head = cfg.precision.head;
    o.protocol = r.protocol;
    o.keep_candidates = r.vis;
    auto result = evaluatePredictor(model->predictor(), r.data, cache, o);
    rows.push_back({cfg.describe(), result.metrics});
    picks = std::move(result.candidates);
    nlohmann::json json = result.metrics;
    json["protocol"] = protocolName(r.protocol);
    json["precision"] = {{"rgb", model::precisionName(cfg.precision.rgb)},
                         {"depth", model::precisionName(cfg.precision.depth)},
                         {"head", model::precisionName(cfg.precision.head)},
                         {"why", cfg.precision.reason}};
    json["camera_rig"] = nlohmann::json::parse(adapted.toJson(reader.rig(), cfg.input_adapter));
    core::writeJsonAtomic(out_dir / "metrics.json", json);
  }
  spdlog::info("eval_waypoint: {} protocol{}", protocolName(r.protocol),
               r.protocol == EvalProtocol::kCwpCompat
                   ? " (WZ's NMS, ground-truth list, mirrored positions, S_way)"
                   : "");
  const bool compat = r.protocol == EvalProtocol::kCwpCompat;
  eval::WaypointMetricsAccumulator uniform(compat), free_space(compat);
  for (int64_t i = 0; i < reader.size(); ++i) {
    const auto s = reader.read(i);
    eval::WaypointEvalSample e = evalSampleOf(s, r.protocol);
    e.nms = data::uniformPriorMap();
    uniform.add(e);
    e.nms = data::freeSpaceMap(data::decodeDepthViews(s.depth, reader.rig().depth), reader.rig());
    free_space.add(e);
    if (i < r.vis) {
      const auto cells =
          i < static_cast<int64_t>(picks.size()) ? picks[i] : eval::candidates(e.nms);
      core::writePng(out_dir / "vis" / (s.viewpoint_id + ".png"),
                     data::sampleOverview(s, 6, cells));
    }
  }
  rows.push_back({"baseline: uniform prior", uniform.result()});
  rows.push_back({"baseline: free space", free_space.result()});
  core::writeFileAtomic(out_dir / "table.md", waypointTable(rows));
  core::writeJsonAtomic(out_dir / "baselines.json", {{"protocol", protocolName(r.protocol)},
                                                     {"uniform_prior", uniform.result()},
                                                     {"free_space", free_space.result()}});
  return rows;
}

}  // namespace smartway::train
