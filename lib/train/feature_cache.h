#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// Feature cache: the frozen encoders run once per dataset. Per-view features go to an HDF5
// file named after the encoders and a hash of their weights,
//   <cache_dir>/<dataset stem>.<rgb encoder>+ddppo.<weights hash>.h5
// holding `rgb` float32 [N, V, F] (absent for depth_only), `depth` float32 [N, V, 2048] and
// attributes naming the encoders, the hash, the dataset's camera rig, sample count and content_id
// (data/waypoint_store.h). The same encoders and weights on the same dataset reuse the file;
// changed weights give another hash, hence another file; a dataset rebuilt in place (another
// content_id) rebuilds it.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "model/waypoint_model.h"

namespace smartway::train {

/// Builds the cache for `dataset` unless a valid one exists (`batch_size` panoramas per encoder
/// call); returns its path.
/// InputError when an existing cache was made from a dataset with another camera rig, or when
/// the dataset's images do not suit the encoders (WaypointModel::checkImageSizes), before any work.
/// Views go through the model's input_adapter (in encode); a cache of resized views is a file of
/// its own (".resized" in the name).
std::filesystem::path ensureFeatureCache(const model::WaypointModel& model,
                                         const std::filesystem::path& dataset,
                                         const std::filesystem::path& cache_dir,
                                         int batch_size = 1);

/// Reads a cache file. Thread safety: one FeatureCache per thread (HDF5 handles are not shared).
class FeatureCache {
 public:
  explicit FeatureCache(const std::filesystem::path& path);
  ~FeatureCache();
  FeatureCache(FeatureCache&&) noexcept;
  int64_t size() const;
  bool hasRgb() const;
  /// Features of `indices`, stacked as the predictor takes them: [B*V, ...].
  model::ViewFeatures read(const std::vector<int64_t>& indices,
                           const model::PredictorOptions& shapes) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace smartway::train
