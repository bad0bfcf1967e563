#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// VLN-CE episodes (docs/reference.md section 7): `{split}.json.gz` holds {"episodes": [...]}, each
// with episode_id, trajectory_id, scene_id ("mp3d/<scan>/<scan>.glb"), start_position [x,y,z],
// start_rotation [x,y,z,w] (a rotation about Y), info.geodesic_distance, goals [{position,
// radius}], reference_path [[x,y,z],...] and instruction.instruction_text; `{split}_gt.json.gz`
// maps the episode id (as a string) to dense `locations`, `actions` and `forward_steps`.
// Positions are habitat's Y-up world, metres.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace smartway::nav {

struct Episode {
  std::string id;  ///< episode_id, as text (the gt file's key)
  int64_t trajectory_id = -1;
  std::string scene_id;  ///< as in the file, e.g. "mp3d/<scan>/<scan>.glb"
  core::Vec3 start_position;
  std::array<double, 4> start_rotation{0, 0, 0, 1};  ///< [x, y, z, w]
  double start_yaw = 0;                              ///< radians, habitat yaw of start_rotation
  double geodesic_distance = 0;                      ///< info.geodesic_distance, metres
  core::Vec3 goal;
  double goal_radius = 3.0;  ///< metres
  std::vector<core::Vec3> reference_path;
  std::string instruction;
  // From the gt file (empty without one):
  std::vector<core::Vec3> gt_locations;  ///< dense, ~0.25 m apart (nDTW's reference)
  std::vector<int> gt_actions;           ///< 0 STOP, 1 FORWARD, 2 LEFT, 3 RIGHT
  int gt_forward_steps = 0;
};

/// Reads an episode file and, when `gt_file` is given, its ground truth. InputError naming the
/// file and the episode for a missing or corrupt file, a malformed episode, or an episode the
/// gt file lacks.
std::vector<Episode> loadEpisodes(const std::filesystem::path& file,
                                  const std::filesystem::path& gt_file = {});

/// Writes episodes as VLN-CE `{episodes}` and `{gt}` files (gzip, atomically).
void writeEpisodes(const std::vector<Episode>& episodes, const std::filesystem::path& file,
                   const std::filesystem::path& gt_file);

struct EpisodeSubset {
  std::filesystem::path ids_file;        ///< one episode id per line ("" = all)
  int limit = 0;                         ///< first N after the id filter (0 = all)
  int shard_index = 0, shard_count = 1;  ///< keep episodes i with i % count == index
};
/// The subset, in file order. InputError for an id the episodes do not have (naming it).
std::vector<Episode> selectEpisodes(const std::vector<Episode>& episodes,
                                    const EpisodeSubset& subset);
/// Parses "i/n" (0 <= i < n). InputError otherwise.
EpisodeSubset parseShard(const std::string& text, EpisodeSubset subset = {});

/// An episode id as a file name (ids come from outside and must not name another folder): every
/// character but letters, digits, '_' and '-' becomes '_'.
std::string episodeFileName(const std::string& id);

/// InputError when `scene_id` would leave `scenes_dir` (empty, absolute, ".."): bad input of the
/// episode file itself, unlike a mesh that is not there yet.
void checkSceneId(const std::string& scene_id);
/// The mesh of `scene_id` under `scenes_dir`: "mp3d/<scan>/<scan>.glb" is looked up as given and
/// as "<scan>/<scan>.glb"; a procedural house id "house_000042" as "house_000042.glb". InputError
/// when the file is missing or the id would leave `scenes_dir` (absolute paths, "..").
std::filesystem::path resolveScenePath(const std::string& scene_id,
                                       const std::filesystem::path& scenes_dir);

}  // namespace smartway::nav
