// The habitat connectivity-graph JSON reader and writer, apart from the graph builder so the
// fuzz harness links only JSON code. Every field is checked: graphs come from other tools.
#include "core/errors.h"
#include "core/json_io.h"
#include "data/nav_graph.h"

namespace smartway::data {

std::map<std::string, NavGraph> readNavGraphs(const std::filesystem::path& path) {
  const auto j = core::readJson(path);
  auto bad = [&](const std::string& why) {
    return core::InputError("bad connectivity graph " + path.string() + ": " + why);
  };
  if (!j.is_object()) throw bad("top level must map scan ids to graphs");
  std::map<std::string, NavGraph> out;
  for (const auto& graph : j.items()) {
    const std::string& scan =
        graph.key();  // named: C++17 lambdas cannot capture structured bindings
    const auto& body = graph.value();
    if (!body.is_object() || !body.contains("nodes") || !body["nodes"].is_object())
      throw bad("scan '" + scan + "' has no 'nodes' map");
    NavGraph g;
    g.scan = scan;
    std::map<std::string, int> index;
    for (const auto& [id, pos] : body["nodes"].items()) {
      try {
        g.positions.push_back(core::vec3FromJson(pos, "node '" + id + "' of scan '" + scan + "'"));
      } catch (const core::InputError& e) {
        throw bad(e.what());
      }
      index[id] = g.nodeCount();
      g.ids.push_back(id);
    }
    if (body.contains("edges")) {
      const auto& edges = body["edges"];
      if (!edges.is_object())
        throw bad("'edges' of scan '" + scan + "' must map edge ids to {\"nodes\": [a, b]}");
      for (const auto& item : edges.items()) {
        const std::string& eid = item.key();
        const auto& edge = item.value();
        auto endpoint = [&](size_t k) {
          const auto& name = edge["nodes"][k];
          if (!name.is_string())
            throw bad("edge '" + eid + "' of scan '" + scan + "': node names must be strings");
          const auto it = index.find(name.get<std::string>());
          if (it == index.end())
            throw bad("edge '" + eid + "' names an unknown node '" + name.get<std::string>() + "'");
          return it->second;
        };
        if (!edge.is_object() || !edge.contains("nodes") || !edge["nodes"].is_array() ||
            edge["nodes"].size() != 2)
          throw bad("edge '" + eid + "' of scan '" + scan + "' needs \"nodes\": [a, b]");
        g.edges.push_back({endpoint(0), endpoint(1)});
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
    for (int i = 0; i < g.nodeCount(); ++i) nodes[g.ids[i]] = core::vec3Json(g.positions[i]);
    for (size_t e = 0; e < g.edges.size(); ++e)
      edges[std::to_string(e)] = {{"nodes", {g.ids[g.edges[e].first], g.ids[g.edges[e].second]}}};
    j[g.scan] = {{"nodes", nodes}, {"edges", edges}};
  }
  core::writeJsonAtomic(path, j);
}

}  // namespace smartway::data
