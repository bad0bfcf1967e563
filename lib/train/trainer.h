#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// Training of the waypoint predictor head on cached encoder features
// (the encoders are frozen).
//
// Loss: train/loss.h. `model.precision.head: bf16` trains with bf16 compute (CPU autocast) over
// fp32 master weights, validates the same way and writes fp32 checkpoints (model::Precision).
// AdamW, gradients zeroed every step (WZ forgot), seeded: the batch order of epoch e and the
// dropout masks depend on (seed, e) only, so a resumed run continues exactly.
//
// Run folder: config.yaml, log.txt, metrics.jsonl (one line per epoch), loss.png,
// checkpoints/latest.pt and checkpoints/best.pt (by `best_metric`), written atomically
// (model/checkpoint.h has the checkpoint format).
#include <filesystem>
#include <string>
#include <vector>

#include "core/result_settings.h"
#include "eval/waypoint_metrics.h"
#include "model/waypoint_model.h"
#include "train/distributed.h"
#include "train/loss.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::train {

/// The validation measure that picks best.pt (`best_metric`).
enum class BestMetric { kOpenPct, kChamfer, kHausdorff, kWayscore, kNumDeltaAbs, kValLoss };
inline constexpr core::EnumName<BestMetric> kBestMetricNames[] = {
    {BestMetric::kOpenPct, "open_pct"},          {BestMetric::kChamfer, "chamfer"},
    {BestMetric::kHausdorff, "hausdorff"},       {BestMetric::kWayscore, "wayscore"},
    {BestMetric::kNumDeltaAbs, "num_delta_abs"}, {BestMetric::kValLoss, "val_loss"},
};

struct TrainConfig {
  std::string train_data;  ///< train split HDF5
  /// More train splits, trained on together with train_data (`extra_train_data: [FILE, ...]`),
  /// e.g. the same houses rendered with another camera rig: a rig-robust predictor
  /// (configs/waypoint/turtlebot_mixed.yaml). Each has its own feature cache; the checkpoint
  /// records every training rig.
  std::vector<std::string> extra_train_data;
  std::string val_data;        ///< validation split HDF5 (val_unseen, as WZ selects)
  std::string cache_dir;       ///< feature cache folder ("" = <train_data's folder>/feature_cache)
  int epochs = 300;            ///< [1, 100000]
  int batch_size = 128;        ///< [1, 65536]
  double lr = 1e-6;            ///< AdamW learning rate, > 0
  double weight_decay = 0.01;  ///< AdamW decoupled weight decay, >= 0
  LossConfig loss;             ///< occupancy_weight, occupancy_loss (train/loss.h)
  BestMetric best_metric = BestMetric::kOpenPct;  ///< which checkpoint is best.pt
  bool cwp_compat_metrics = false;  ///< validate with WZ's whole protocol (train::EvalProtocol)
  uint64_t seed = 0;
  /// Panoramas per encoder call while caching, [1, 1024]. One (12 views) is fastest here: 8 ran
  /// DINOv2 3x and DD-PPO 1.6x slower per sample (activations of 96 views thrash memory).
  int feature_batch = 1;
  int checkpoint_every = 1;  ///< epochs between checkpoints (the last epoch always writes one)

  static TrainConfig fromConfig(const core::ConfigSection& section);
};

struct EpochRecord {
  int epoch = 0;
  double train_loss = 0, train_mse = 0, train_occupancy = 0, val_loss = 0;
  eval::WaypointMetrics val;
  double seconds = 0;
};

/// Higher is better for open_pct and wayscore, lower for the rest.
bool betterMetric(BestMetric metric, double candidate, double best);
double metricValue(BestMetric metric, const EpochRecord& record);

/// What `--resume` compares with the settings checkpoints/latest.pt was trained under
/// (core/result_settings.h, ours): any other setting is resumed with a warning naming it, since
/// changing the learning rate part-way can be meant (the architecture and the encoders' weights
/// are refused by the resume itself). `threads`, `train.epochs` (extending a run is what --resume
/// is for), `train.checkpoint_every`, `train.feature_batch`, `train.cache_dir` and
/// `model.precision.allow_emulated` are free. Without `resume` the run starts over.
core::ResultSettingsOptions trainResultSettings(bool resume);

/// Runs (or, with `resume`, continues) training; writes the run folder under `out_dir`.
/// `model_yaml` is the resolved `model:` section, stored in checkpoints.
/// With an active `dist`, every rank calls this; rank 0 validates and writes the run folder.
std::vector<EpochRecord> trainWaypointPredictor(const model::WaypointModelConfig& model_config,
                                                const std::string& model_yaml,
                                                const TrainConfig& config,
                                                const std::filesystem::path& out_dir, bool resume,
                                                const Distributed& dist = Distributed());

}  // namespace smartway::train
