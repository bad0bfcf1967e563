#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// WaypointStore: the HDF5 schema of waypoint samples (one file per split) and its streaming
// reader and writer. Schema version 1, documented in the README:
//
//   attributes  schema = "smartway.waypoints", schema_version = 1, camera_rig (JSON),
//               targets (JSON of the TargetConfig used), content_id (16 hex digits: a hash of
//               every sample's data in order, so a rebuilt file tells its caches apart even at
//               the same path and sample count; absent in files from before 2026-12-24)
//   rgb         uint8   [N, V, H, W, 3]   V views of the rig, RGB
//   depth       float16 [N, V, Hd, Wd]    as the rig encodes it (normalised to [0, 1] by default)
//   target      float32 [N, 120, 12]      ground-truth heatmap (obstacle-masked)
//   obstacle    uint8   [N, 120, 12]      1 = blocked (CWP)
//   occupancy   uint8   [N, 120, 12]      1 = free (SmartWay mask M)
//   position    float32 [N, 3]            viewpoint, world metres (Y up)
//   yaw         float32 [N]               panorama heading (habitat yaw, radians)
//   neighbour_offsets   int64 [N + 1]     sample i's neighbours are rows offsets[i] .. offsets[i+1]
//   neighbour_positions float32 [M, 3]    every graph neighbour, also those past 3.25 m
//   scene_id, viewpoint_id   fixed 64-byte strings [N]
//
// Datasets are chunked one sample per chunk and gzip-compressed; the reader reads one sample
// at a time (hyperslabs), never the whole file. Every problem with a file is an InputError.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/camera_rig.h"
#include "core/image.h"
#include "data/targets.h"

namespace smartway::data {

inline constexpr int kSchemaVersion = 1;
/// The most samples a file may hold: a corrupt header cannot make the reader allocate for more.
inline constexpr int64_t kMaxSamples = int64_t{1} << 27;

struct WaypointSample {
  std::string scene_id, viewpoint_id;
  Vec3 position;
  float yaw = 0.f;
  std::vector<core::ImageU8> rgb;     ///< one per view (may be empty when not read)
  std::vector<core::ImageF32> depth;  ///< one per view, as encoded by the rig
  Heatmap target{};
  CellMask obstacle{}, occupancy{};
  std::vector<Vec3> neighbours;
};

/// Thread safety: one writer per file and thread.
class WaypointWriter {
 public:
  /// Starts `path` (written to a temporary file; commit() puts it in place atomically).
  WaypointWriter(const std::filesystem::path& path, const core::CameraRigConfig& rig,
                 const std::string& targets_json = "{}");
  ~WaypointWriter();  // without commit() the temporary file is removed
  void append(const WaypointSample& sample);
  void commit();
  int64_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// How a WaypointReader will be read.
enum class WaypointAccess {
  kRandom,     ///< samples in any order (training, evaluation): each dataset keeps up to 32 MiB of
               ///< whole chunks, so a chunk is inflated once, not once per sample in it
  kSequential  ///< one pass in index order (the feature cache): 1 MiB per dataset, the chunk it is
               ///< in; the random-access caches filled as such a pass went, ~30 KiB per sample
};

/// Thread safety: one reader per thread (HDF5 handles are not shared); several readers may
/// open the same file.
class WaypointReader {
 public:
  /// Opens and validates a file; InputError names the file and what is wrong.
  explicit WaypointReader(const std::filesystem::path& path,
                          WaypointAccess access = WaypointAccess::kRandom);
  ~WaypointReader();
  WaypointReader(WaypointReader&&) noexcept;

  int64_t size() const;
  const core::CameraRigConfig& rig() const;
  const std::string& targetsJson() const;
  /// The `content_id` attribute ("" for files written before it existed).
  const std::string& contentId() const;
  /// Reads sample i; images only when `with_images`.
  WaypointSample read(int64_t index, bool with_images = true) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// IEEE half-precision conversions (round to nearest even), as HDF5/numpy float16.
uint16_t floatToHalf(float value);
float halfToFloat(uint16_t bits);

}  // namespace smartway::data
