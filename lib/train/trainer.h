#pragma once
// Training of the waypoint predictor head on cached encoder features (the encoders are frozen).
//
// Loss = MSE(logits, target) with CWP's normalisation (summed, divided by batch and by 120)
//      + occupancy_weight x BCE-with-logits(logits, M) against the occupancy mask M (1 = free):
//        `occupancy_loss: all` averages over every cell (SmartWay), `blocked` over the cells M
//        marks blocked only, `none` drops the term. Both parts are logged separately.
// `model.predictor_bf16: true` trains with bf16 compute (CPU autocast) over fp32 master weights.
// AdamW, gradients zeroed every step (WZ forgot), seeded: the batch order of epoch e and the
// dropout masks depend on (seed, e) only, so a resumed run continues exactly.
//
// Run folder: config.yaml, log.txt, metrics.jsonl (one line per epoch), loss.png,
// checkpoints/latest.pt and checkpoints/best.pt (by `best_metric`), written atomically. A
// checkpoint is a pickled dict Python's torch.load reads: format, model config (YAML), epoch,
// predictor weights {name: tensor}, optimizer state, encoder hash, metrics (JSON).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "eval/waypoint_metrics.h"
#include "model/waypoint_model.h"
#include "train/distributed.h"

namespace smartway::core {
class ConfigSection;
}
namespace smartway::data {
struct WaypointSample;
}

namespace smartway::train {

struct TrainConfig {
  std::string train_data;          ///< train split HDF5
  std::string val_data;            ///< validation split HDF5 (val_unseen, as WZ selects)
  std::string cache_dir;           ///< feature cache folder ("" = <train_data's folder>/feature_cache)
  int epochs = 300;                ///< [1, 100000]
  int batch_size = 128;            ///< [1, 65536]
  double lr = 1e-6;                ///< AdamW learning rate, > 0
  double weight_decay = 0.01;      ///< AdamW decoupled weight decay, >= 0
  double occupancy_weight = 0.5;   ///< lambda of the occupancy BCE, >= 0
  std::string occupancy_loss = "all";   ///< all, blocked, none
  std::string best_metric = "open_pct"; ///< open_pct, chamfer, hausdorff, wayscore, num_delta_abs, val_loss
  bool cwp_compat_metrics = false;  ///< validation distances with WZ's mirrored predictions
  uint64_t seed = 0;
  /// Panoramas per encoder call while caching, [1, 1024]. One (12 views) is fastest here: 8 ran
  /// DINOv2 3x and DD-PPO 1.6x slower per sample (activations of 96 views thrash memory).
  int feature_batch = 1;
  int checkpoint_every = 1;        ///< epochs between checkpoints (the last epoch always writes one)

  static TrainConfig fromConfig(const core::ConfigSection& section);
};

/// Float logits [B, 120, 12] of cached features whatever the predictor's dtype. `bf16_autocast`:
/// CPU autocast in bfloat16 over fp32 parameters (how predictor_bf16 trains: fp32 master weights).
torch::Tensor predictorLogits(model::WaypointPredictor& predictor, const model::ViewFeatures& features,
                              bool bf16_autocast);

/// The metric inputs of a stored sample (its NMS map left empty).
eval::WaypointEvalSample evalSampleOf(const data::WaypointSample& sample);

struct LossParts {
  torch::Tensor mse, occupancy, total;
};

/// The training loss on logits [B, 120, 12], targets [B, 120, 12] and masks M [B, 120, 12].
/// Under data parallelism each rank sees a shard: `global_batch` (samples in the global batch)
/// and `global_blocked` (blocked cells in it) normalise so that the ranks' losses sum to the
/// single-process loss; both default to this batch.
LossParts waypointLoss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& occupancy,
                       const TrainConfig& config, int64_t global_batch = -1, double global_blocked = -1);

struct EpochRecord {
  int epoch = 0;
  double train_loss = 0, train_mse = 0, train_occupancy = 0, val_loss = 0;
  eval::WaypointMetrics val;
  double seconds = 0;
};

/// Higher is better for open_pct and wayscore, lower for the rest.
bool betterMetric(const std::string& metric, double candidate, double best);
double metricValue(const std::string& metric, const EpochRecord& record);

/// Runs (or, with `resume`, continues) training; writes the run folder under `out_dir`.
/// `model_yaml` is the resolved `model:` section, stored in checkpoints.
/// With an active `dist`, every rank calls this; rank 0 validates and writes the run folder.
std::vector<EpochRecord> trainWaypointPredictor(const model::WaypointModelConfig& model_config,
                                                const std::string& model_yaml, const TrainConfig& config,
                                                const std::filesystem::path& out_dir, bool resume,
                                                const Distributed& dist = Distributed());

/// Evaluates the predictor on a dataset through its feature cache; fills `mean_loss` when asked.
/// `bf16_autocast`: bf16 compute over the (fp32) parameters, as training with predictor_bf16.
eval::WaypointMetrics evaluatePredictor(model::WaypointPredictor& predictor, const model::NmsOptions& nms,
                                        const std::filesystem::path& dataset, const std::filesystem::path& cache,
                                        bool cwp_compat, int batch_size, double* mean_loss = nullptr,
                                        const TrainConfig* loss_config = nullptr, bool bf16_autocast = false);

struct Checkpoint {
  std::string model_yaml;
  int epoch = 0;
  std::map<std::string, torch::Tensor> predictor;
  std::string optimizer_state;  ///< LibTorch archive bytes
  std::string encoder_hash;
  std::string metrics_json;
  double best_value = 0;
  int64_t seed = 0;             ///< the torch seed random-init encoders were built with
};
void saveCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
/// InputError for a missing file or one that is not a SmartWay waypoint checkpoint.
Checkpoint loadCheckpoint(const std::filesystem::path& path);

/// The model config stored in a checkpoint (random encoders are re-created from `seed`).
model::WaypointModelConfig modelConfigOf(const Checkpoint& checkpoint);

/// Seeds torch and builds the model, so random-init encoders are the same in every process.
std::unique_ptr<model::WaypointModel> buildSeededModel(const model::WaypointModelConfig& config, uint64_t seed);

/// The trained model of a checkpoint: its config, its encoders (weight files or re-seeded random
/// init; InputError unless they hash as in training) and its predictor weights.
std::unique_ptr<model::WaypointModel> modelFromCheckpoint(const Checkpoint& checkpoint);

}  // namespace smartway::train
