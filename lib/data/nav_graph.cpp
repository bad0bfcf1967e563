#include "data/nav_graph.h"

#include <algorithm>

#include "core/config.h"
#include "sim/navmesh.h"

namespace smartway::data {

NavGraphConfig NavGraphConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  NavGraphConfig c;
  c.spacing_m = s.getDouble("spacing_m", c.spacing_m, {0.0, 10.0, true});
  c.max_edge_m = s.getDouble("max_edge_m", c.max_edge_m, Bounds::positive());
  c.max_viewpoints = s.getInt("max_viewpoints", c.max_viewpoints, Bounds::between(1, 100000));
  c.candidates = s.getInt("candidates", c.candidates, Bounds::atLeast(1));
  return c;
}

std::vector<std::vector<int>> NavGraph::adjacency() const {
  std::vector<std::vector<int>> adj(ids.size());
  for (const auto& [a, b] : edges) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  return adj;
}

NavGraph buildNavGraph(const sim::NavMesh& navmesh, const std::string& scan,
                       const NavGraphConfig& config, std::mt19937_64& rng) {
  // Dart throwing: random navmesh points, each kept when at least spacing_m from every kept
  // one. Neighbours then sit between one and two spacings apart, like MP3D viewpoints.
  NavGraph g;
  g.scan = scan;
  const float spacing = static_cast<float>(config.spacing_m);
  for (int i = 0; i < config.candidates && g.nodeCount() < config.max_viewpoints; ++i) {
    const Vec3 p = navmesh.randomPoint(rng);
    bool far_enough = true;
    for (const Vec3& q : g.positions)
      far_enough =
          far_enough && ((q - p).horizontalNorm() >= spacing || std::abs(q.y - p.y) > 1.0f);
    if (!far_enough) continue;
    g.ids.push_back(scan + "_" + std::to_string(g.positions.size()));
    g.positions.push_back(p);
  }
  const float max_edge = static_cast<float>(config.max_edge_m);
  for (int a = 0; a < g.nodeCount(); ++a)
    for (int b = a + 1; b < g.nodeCount(); ++b) {
      const Vec3 d = g.positions[b] - g.positions[a];
      if (d.horizontalNorm() > max_edge || std::abs(d.y) > 0.5f) continue;
      if (navmesh.visible(g.positions[a], g.positions[b]) &&
          navmesh.visible(g.positions[b], g.positions[a]))
        g.edges.push_back({a, b});
    }
  return g;
}

}  // namespace smartway::data
