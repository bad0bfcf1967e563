#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// NavMesh: walkable surface of a Scene, built with Recast and queried with Detour, with
// habitat-sim's defaults (docs/reference.md section 2; docs/engines.md lists the Debian build's traps).
//
// Points are world metres (Y up). A query point is first snapped to the nearest polygon
// within `snap_half_extents_m`; points farther than that are "off the navmesh".
// Islands are connected components of the polygon graph; the main island is the largest by
// area (furniture tops form small islands of their own). Polygons of (nearly) zero area are not
// walkable, as in habitat-sim.
//
// Thread safety: every const method may be called from several threads at once on one NavMesh
// (each concurrent call borrows its own Detour query object from an internal pool; the mesh
// itself is read-only after build/load). randomPoint draws only from the caller's `rng`.
// Moving or destroying a NavMesh while another thread queries it is not allowed.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::sim {

/// Recast build settings, world units (Recast's voxel units are derived from them).
struct NavMeshConfig {
  double cell_size = 0.05;               ///< voxel xz size, metres, (0, 1]
  double cell_height = 0.2;              ///< voxel y size, metres, (0, 1]
  double agent_height = 1.5;             ///< clearance needed above the floor, metres, > 0
  double agent_radius = 0.1;             ///< erosion from walls, metres, >= 0
  double agent_max_climb = 0.2;          ///< highest step walked up, metres, >= 0
  double agent_max_slope_deg = 45.0;     ///< steepest walkable slope, degrees, [0, 90)
  double region_min_size = 20;           ///< regions smaller than this^2 cells are dropped
  double region_merge_size = 20;         ///< regions smaller than this^2 cells merge
  double edge_max_len = 12.0;            ///< longest contour edge, metres (habitat: 12)
  double edge_max_error = 1.3;           ///< contour simplification error, voxels
  int verts_per_poly = 6;                ///< [3, 6]
  double detail_sample_dist = 6.0;       ///< detail mesh sample spacing, in cell sizes
  double detail_sample_max_error = 1.0;  ///< detail mesh error, in cell heights

  static NavMeshConfig fromConfig(const core::ConfigSection& section);
};

struct StepResult {
  Vec3 position;          ///< where the agent ends up
  bool collided = false;  ///< the navmesh shortened the step (habitat's rule)
};

class NavMesh {
 public:
  /// Builds from the scene's triangles. InputError when nothing is walkable.
  static NavMesh build(const Scene& scene, const NavMeshConfig& config = {});
  /// Loads a cache written by save(), or habitat-sim's own `.navmesh` file (versions 1 and 2,
  /// one tile: what habitat-sim writes, and what MP3D's habitat download holds beside each scan),
  /// so a scene runs on the navmesh habitat ran it on. A version-1 habitat file keeps no build
  /// settings: config() then has its tile's cell size and agent size, and habitat's defaults.
  /// InputError for a missing or corrupt file.
  static NavMesh load(const std::filesystem::path& path);
  /// Writes the cache atomically.
  void save(const std::filesystem::path& path) const;

  NavMesh(NavMesh&&) noexcept;
  NavMesh& operator=(NavMesh&&) noexcept;
  ~NavMesh();

  const NavMeshConfig& config() const;
  int polygonCount() const;
  /// Walkable area of the main island (or of all islands), square metres (horizontal).
  double area(bool main_island_only = true) const;
  int islandCount() const;
  int mainIsland() const;
  /// World bounds of the navmesh polygons.
  Bounds3 bounds() const;

  /// Nearest navmesh point within the snap extents, or nullopt.
  std::optional<Vec3> snap(const Vec3& point) const;
  /// True when `point` lies on the navmesh (horizontally within 1 cm, vertically within
  /// `max_y_delta` m), as habitat's is_navigable.
  bool isNavigable(const Vec3& point, double max_y_delta = 0.5) const;
  /// Island of the polygon under `point`, -1 when off the navmesh.
  int islandOf(const Vec3& point) const;
  /// A uniformly random point of `island` (-1: the main island), reproducible from `rng`.
  Vec3 randomPoint(std::mt19937_64& rng, int island = -1) const;
  /// Geodesic (shortest path) length in metres; infinity across islands or off the mesh.
  double geodesicDistance(const Vec3& a, const Vec3& b) const;
  /// Corner points of the shortest path (start and end included); empty when unreachable.
  std::vector<Vec3> shortestPath(const Vec3& a, const Vec3& b) const;
  /// Straight-line visibility along the navmesh surface (no wall in between).
  bool visible(const Vec3& a, const Vec3& b) const;
  /// One agent step from `start` towards `end`. Sliding: Detour moveAlongSurface (the agent
  /// slides along walls). Without sliding the agent stops where the segment meets a wall.
  StepResult tryStep(const Vec3& start, const Vec3& end, bool allow_sliding = true) const;

  Vec3 snapHalfExtents() const;

 private:
  struct Impl;
  explicit NavMesh(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// `<mesh>.navmesh` beside a mesh file, where a scene's navmesh file lives: our houses' caches,
/// habitat-sim's own for MP3D scans.
std::filesystem::path navMeshFileOf(const std::filesystem::path& mesh_path);
/// Where a scene whose navmesh file is `file` (navMeshFileOf) gets its navmesh, as run records
/// say it: the file's path, or "built" when there is no such file (sceneNavMesh).
std::string navMeshOrigin(const std::filesystem::path& file);
/// Loads the navmesh file `file` of scene `scene` where it exists, so that a long run refuses a
/// corrupt one before its first scene rather than when that scene comes up (a few milliseconds a
/// file; the scene loads it again). InputError naming the file and the two ways out.
void checkNavMeshFile(const std::filesystem::path& file, const std::string& scene);
/// The navmesh of the scene read from `mesh_path`: its navMeshFileOf file when there is one (so
/// an MP3D scan runs on the navmesh habitat ran it on), else built from `scene` with `config`
/// (and not written anywhere). InputError for a corrupt file or a scene with nothing walkable.
NavMesh sceneNavMesh(const Scene& scene, const std::filesystem::path& mesh_path,
                     const NavMeshConfig& config);

}  // namespace smartway::sim
