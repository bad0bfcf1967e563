#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// The waypoint dataset builder: scenes -> navigation graphs -> panoramas -> targets -> HDF5.
//
// Scenes are procedural houses (generated per split from a seed) and/or scene files the user
// brings (optionally with their connectivity graph). Splits are by scene: train and val_unseen
// scenes are disjoint; val_seen holds out a share of the train scenes' viewpoints.
//
// Resumable per scene: each (split, scene) is written as its own shard
// DIR/shards/<split>/<scene>.h5 (atomically); a re-run skips finished shards, then merges the
// shards into DIR/<split>.h5. Scenes, navmeshes and graphs are kept under DIR/scenes/ and
// DIR/graphs/ for the later stages.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/camera_rig.h"
#include "core/result_settings.h"
#include "data/nav_graph.h"
#include "data/targets.h"
#include "sim/house_generator.h"
#include "sim/navmesh.h"
#include "sim/scene.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::data {

struct SceneSource {
  std::string split;                     ///< train or val_unseen
  std::string path;                      ///< mesh file
  sim::UpAxis up_axis = sim::UpAxis::Y;  ///< `up_axis: y | z`
  std::string graph;  ///< connectivity-graph JSON ("" = build one on the navmesh)
  std::string scan;   ///< scan id inside the graph file ("" = the mesh file's stem)
};

struct ProceduralSplit {
  std::string split;  ///< train or val_unseen
  int count = 0;      ///< houses, [0, 100000]
  uint64_t seed = 0;  ///< house i has seed + i
};

struct DatasetConfig {
  core::CameraRigConfig camera;
  sim::HouseGeneratorConfig house;
  sim::NavMeshConfig navmesh;
  NavGraphConfig graph;
  TargetConfig targets;
  std::vector<ProceduralSplit> procedural = {{"train", 8, 0}, {"val_unseen", 2, 100000}};
  std::vector<SceneSource> scenes;
  double val_seen_fraction = 0.1;  ///< share of train-scene viewpoints written to val_seen, [0, 1)
  uint64_t seed = 0;               ///< viewpoint sampling and panorama yaws
  int vis_samples = 6;             ///< overview pictures written to DIR/vis/ (first samples built)

  static DatasetConfig fromConfig(const core::ConfigSection& root);
};

struct DatasetStats {
  int scenes = 0, scenes_skipped = 0;
  int viewpoints = 0, kept = 0, dropped_no_target = 0, dropped_low_peak = 0;
  std::map<std::string, int64_t> samples_per_split;
  /// Of the written graphs (all scenes, resumed ones too): mean edges per viewpoint.
  double graph_mean_degree = 0;
  int64_t graph_viewpoints = 0, graph_edges = 0;
  /// Of the written samples: mean ground-truth waypoints per viewpoint (MP3D: about 3.6), per split.
  std::map<std::string, double> waypoints_per_viewpoint;
  double seconds = 0;
};

/// What a resumed dataset folder's shards must share (core/result_settings.h, ours): every
/// resolved setting except the thread count, the pictures and the procedural house counts (house
/// i of a seed is the same house at any count, so a larger count adds shards), with the content
/// of the navmesh file beside each listed scene's mesh ("navmesh of <scan>"; "no file": built,
/// sim::sceneNavMesh). build_waypoint_data refuses to resume shards/ under other settings.
core::ResultSettingsOptions datasetResultSettings(const DatasetConfig& config);

/// The navmesh file beside each listed scene's mesh (sim::navMeshFileOf; where it is absent the
/// navmesh is built): scan -> file. Procedural houses, whose navmesh is built, are left out.
std::map<std::string, std::filesystem::path> listedSceneNavMeshFiles(const DatasetConfig& config);

/// Builds (or resumes) the dataset under `out_dir`, rendering with `threads` threads.
DatasetStats buildWaypointDataset(const DatasetConfig& config, const std::filesystem::path& out_dir,
                                  int threads);

/// The split names, in file order.
const std::vector<std::string>& splitNames();

}  // namespace smartway::data
