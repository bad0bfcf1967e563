#include "data/nav_graph.h"

#include <algorithm>

#include "core/config.h"
#include "core/errors.h"
#include "core/json_io.h"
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

NavGraph buildNavGraph(const sim::NavMesh& navmesh, const std::string& scan, const NavGraphConfig& config,
                       std::mt19937_64& rng) {
  // Dart throwing: random navmesh points, each kept when at least spacing_m from every kept
  // one. Neighbours then sit between one and two spacings apart, like MP3D viewpoints.
  NavGraph g;
  g.scan = scan;
  const float spacing = static_cast<float>(config.spacing_m);
  for (int i = 0; i < config.candidates && g.nodeCount() < config.max_viewpoints; ++i) {
    const Vec3 p = navmesh.randomPoint(rng);
    bool far_enough = true;
    for (const Vec3& q : g.positions) far_enough = far_enough && ((q - p).horizontalNorm() >= spacing || std::abs(q.y - p.y) > 1.0f);
    if (!far_enough) continue;
    g.ids.push_back(scan + "_" + std::to_string(g.positions.size()));
    g.positions.push_back(p);
  }
  const float max_edge = static_cast<float>(config.max_edge_m);
  for (int a = 0; a < g.nodeCount(); ++a)
    for (int b = a + 1; b < g.nodeCount(); ++b) {
      const Vec3 d = g.positions[b] - g.positions[a];
      if (d.horizontalNorm() > max_edge || std::abs(d.y) > 0.5f) continue;
      if (navmesh.visible(g.positions[a], g.positions[b]) && navmesh.visible(g.positions[b], g.positions[a]))
        g.edges.push_back({a, b});
    }
  return g;
}

std::map<std::string, NavGraph> readNavGraphs(const std::filesystem::path& path) {
  const auto j = core::readJson(path);
  auto bad = [&](const std::string& why) { return core::InputError("bad connectivity graph " + path.string() + ": " + why); };
  if (!j.is_object()) throw bad("top level must map scan ids to graphs");
  std::map<std::string, NavGraph> out;
  for (const auto& [scan, body] : j.items()) {
    if (!body.contains("nodes") || !body["nodes"].is_object()) throw bad("scan '" + scan + "' has no 'nodes' map");
    NavGraph g;
    g.scan = scan;
    std::map<std::string, int> index;
    for (const auto& [id, pos] : body["nodes"].items()) {
      if (!pos.is_array() || pos.size() != 3 || !pos[0].is_number())
        throw bad("node '" + id + "' of scan '" + scan + "' is not [x, y, z]");
      index[id] = g.nodeCount();
      g.ids.push_back(id);
      g.positions.push_back({pos[0].get<float>(), pos[1].get<float>(), pos[2].get<float>()});
    }
    if (body.contains("edges")) {
      for (const auto& [eid, edge] : body["edges"].items()) {
        if (!edge.contains("nodes") || !edge["nodes"].is_array() || edge["nodes"].size() != 2)
          throw bad("edge '" + eid + "' of scan '" + scan + "' needs \"nodes\": [a, b]");
        const auto a = index.find(edge["nodes"][0].get<std::string>());
        const auto b = index.find(edge["nodes"][1].get<std::string>());
        if (a == index.end() || b == index.end()) throw bad("edge '" + eid + "' names an unknown node");
        g.edges.push_back({a->second, b->second});
      }
    }
    out[scan] = std::move(g);
  }
  return out;
}

void writeNavGraphs(const std::filesystem::path& path, const std::vector<NavGraph>& graphs) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& g : graphs) {
    nlohmann::json nodes = nlohmann::json::object(), edges = nlohmann::json::object();
    for (int i = 0; i < g.nodeCount(); ++i) nodes[g.ids[i]] = {g.positions[i].x, g.positions[i].y, g.positions[i].z};
    for (size_t e = 0; e < g.edges.size(); ++e)
      edges[std::to_string(e)] = {{"nodes", {g.ids[g.edges[e].first], g.ids[g.edges[e].second]}}};
    j[g.scan] = {{"nodes", nodes}, {"edges", edges}};
  }
  core::writeJsonAtomic(path, j);
}

}  // namespace smartway::data
