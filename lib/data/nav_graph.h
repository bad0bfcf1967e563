#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// NavGraph: viewpoints and their traversable edges, the source of waypoint ground truth
// (docs/reference.md section 3). Reads and writes the habitat connectivity-graph JSON
//   {scan: {"nodes": {id: [x, y, z]}, "edges": {eid: {"nodes": [a, b]}}}}
// so users can bring the MP3D graphs, or builds one on a navmesh with MP3D-like spacing.
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry.h"

namespace smartway::core {
class ConfigSection;
}
namespace smartway::sim {
class NavMesh;
}

namespace smartway::data {

using core::Vec3;

struct NavGraphConfig {
  double spacing_m = 2.0;    ///< minimum horizontal distance between viewpoints, metres, (0, 10]
  double max_edge_m = 3.25;  ///< longest edge, metres (CWP's 3.25 m radius), > 0
  int max_viewpoints = 200;  ///< per scene, [1, 100000]
  int candidates = 4000;     ///< random navmesh points tried per scene, >= 1
  static NavGraphConfig fromConfig(const core::ConfigSection& section);
};

struct NavGraph {
  std::string scan;
  std::vector<std::string> ids;  ///< node ids, index = node number
  std::vector<Vec3> positions;   ///< world metres, on the navmesh
  std::vector<std::pair<int, int>> edges;

  /// Neighbour lists by node number.
  std::vector<std::vector<int>> adjacency() const;
  int nodeCount() const { return static_cast<int>(ids.size()); }
};

/// Samples viewpoints on the navmesh's main island (random points at least spacing apart) and
/// connects pairs that are at most max_edge_m apart and visible both ways
/// on the navmesh. Deterministic for a given rng state.
NavGraph buildNavGraph(const sim::NavMesh& navmesh, const std::string& scan,
                       const NavGraphConfig& config, std::mt19937_64& rng);

/// Reads every scan of a connectivity-graph JSON file (plain or .gz). InputError on bad content.
std::map<std::string, NavGraph> readNavGraphs(const std::filesystem::path& path);
/// Writes graphs to a connectivity-graph JSON file atomically.
void writeNavGraphs(const std::filesystem::path& path, const std::vector<NavGraph>& graphs);

}  // namespace smartway::data
