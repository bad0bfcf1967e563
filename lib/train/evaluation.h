#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// Waypoint evaluation of a predictor on an HDF5 split through its
// feature cache, next to the checkpoint-free baselines (data/baselines.h), with the metrics of
// docs/reference.md section 6 (eval/waypoint_metrics.h). Used by train_waypoint's validation and by
// eval_waypoint (evaluateWaypointRun writes its whole run folder).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eval/waypoint_metrics.h"
#include "model/waypoint_model.h"
#include "train/loss.h"

namespace smartway::data {
struct WaypointSample;
class WaypointReader;
}  // namespace smartway::data

namespace smartway::train {

/// The feature cache folder of a dataset when none is configured: <dataset's folder>/feature_cache.
std::filesystem::path defaultFeatureCacheDir(const std::filesystem::path& dataset);

/// The evaluation protocol (docs/reference.md section 6).
///   default     corrected NMS (integer row, circular rows, no column wrap), every stored
///               neighbour as ground truth, true prediction positions, S_way per sample
///   cwp_compat  WZ's eval.py exactly: its NMS quirks, its ground-truth list
///               (data::cwpGroundTruthNeighbours), x-mirrored predictions, its S_way
/// The protocol overrides the model's own nms.cwp_compat, so a run never mixes the two.
enum class EvalProtocol { kDefault, kCwpCompat };
const char* protocolName(EvalProtocol protocol);
/// The NMS options of `protocol` on top of a model's (K, windows and threshold are kept).
model::NmsOptions protocolNms(model::NmsOptions nms, EvalProtocol protocol);

/// The metric inputs of a stored sample under `protocol` (its NMS map left empty).
eval::WaypointEvalSample evalSampleOf(const data::WaypointSample& sample,
                                      EvalProtocol protocol = EvalProtocol::kDefault);

/// Targets and occupancy masks of `indices` as float tensors [B, 120, 12], and the metric inputs
/// when `with_eval_samples`.
struct TargetBatch {
  torch::Tensor target, occupancy;
  std::vector<eval::WaypointEvalSample> eval;
};
TargetBatch readTargetBatch(const data::WaypointReader& reader, const std::vector<int64_t>& indices,
                            bool with_eval_samples, EvalProtocol protocol = EvalProtocol::kDefault);

struct PredictorEvalOptions {
  model::NmsOptions nms;  ///< the model's; protocolNms applies the protocol
  model::Precision head = model::Precision::kFp32;  ///< as the model config says (Precision)
  EvalProtocol protocol = EvalProtocol::kDefault;
  int batch_size = 64;               ///< samples per predictor call, >= 1
  const LossConfig* loss = nullptr;  ///< also compute the mean loss (validation)
  int keep_candidates = 0;  ///< return the candidate cells of the first N samples (pictures)
};

struct PredictorEvalResult {
  eval::WaypointMetrics metrics;
  double mean_loss = 0;                                      ///< when options.loss is set
  std::vector<std::vector<std::pair<int, int>>> candidates;  ///< first keep_candidates samples
};

/// Evaluates the predictor head on a dataset through its feature cache (eval mode, no grad).
/// InputError when the cache does not belong to the dataset.
PredictorEvalResult evaluatePredictor(model::WaypointPredictor& predictor,
                                      const std::filesystem::path& dataset,
                                      const std::filesystem::path& cache,
                                      const PredictorEvalOptions& options);

/// What eval_waypoint runs.
struct WaypointEvalRequest {
  std::filesystem::path checkpoint;  ///< "" = baselines only
  std::filesystem::path data;        ///< the HDF5 split
  std::filesystem::path cache_dir;   ///< "" = defaultFeatureCacheDir(data)
  EvalProtocol protocol = EvalProtocol::kDefault;
  int vis = 8;                                      ///< pictures of the first N samples
  std::optional<model::PrecisionConfig> precision;  ///< `precision`: replaces the checkpoint's
};

struct WaypointEvalRow {
  std::string name;
  eval::WaypointMetrics metrics;
};

/// Evaluates the checkpoint (if any) and both baselines; writes `out_dir`/metrics.json (the
/// model, with "protocol" and "camera_rig": {training, evaluation, changed, resized}), baselines.json, table.md and vis/<viewpoint>.png. Returns the rows,
/// model first.
std::vector<WaypointEvalRow> evaluateWaypointRun(const WaypointEvalRequest& request,
                                                 const std::filesystem::path& out_dir);

/// The rows in the layout of SmartWay's Table II (markdown).
std::string waypointTable(const std::vector<WaypointEvalRow>& rows);

}  // namespace smartway::train
