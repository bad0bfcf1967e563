#include "nav/episode_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

#include "core/config.h"
#include "core/errors.h"
#include "nav/turns.h"

namespace smartway::nav {
using core::Vec3;

EpisodeGeneratorConfig EpisodeGeneratorConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  EpisodeGeneratorConfig c;
  c.episodes_per_scene =
      s.getInt("episodes_per_scene", c.episodes_per_scene, Bounds::between(1, 10000));
  c.min_edges = s.getInt("min_edges", c.min_edges, Bounds::between(1, 50));
  c.max_edges = s.getInt("max_edges", c.max_edges, Bounds::between(c.min_edges, 50));
  c.min_length_m = s.getDouble("min_length_m", c.min_length_m, Bounds::atLeast(0));
  c.max_length_m = s.getDouble("max_length_m", c.max_length_m, Bounds::atLeast(c.min_length_m));
  c.min_rooms_crossed = s.getInt("min_rooms_crossed", c.min_rooms_crossed, Bounds::between(0, 12));
  c.goal_radius_m = s.getDouble("goal_radius_m", c.goal_radius_m, Bounds::positive());
  c.landmark_m = s.getDouble("landmark_m", c.landmark_m, Bounds::positive());
  c.location_step_m = s.getDouble("location_step_m", c.location_step_m, {0.0, 5.0, true});
  c.attempts = s.getInt("attempts", c.attempts, Bounds::atLeast(1));
  return c;
}

double turnAngle(const std::vector<Vec3>& path, size_t i) {
  const Vec3 a = path[i] - path[i - 1], b = path[i + 1] - path[i];
  const double heading = std::atan2(-a.x, -a.z);           // habitat yaw of segment a
  return core::wrapPi(core::bearingOfVector(heading, b));  // clockwise, right positive
}

std::string turnWord(double t) { return turnWords(kInstructionTurns, t); }

namespace {
double horizontalDistanceToBox(const Vec3& p, const SceneObjectBox& o) {
  const double dx = std::max({0.0, double(o.min.x - p.x), double(p.x - o.max.x)});
  const double dz = std::max({0.0, double(o.min.z - p.z), double(p.z - o.max.z)});
  return std::hypot(dx, dz);
}

// Points every `step` metres along a polyline (both ends included).
std::vector<Vec3> resample(const std::vector<Vec3>& line, double step) {
  std::vector<Vec3> out;
  if (line.empty()) return out;
  out.push_back(line.front());
  double carry = 0;
  for (size_t i = 1; i < line.size(); ++i) {
    const Vec3 d = line[i] - line[i - 1];
    const double len = d.norm();
    double at = step - carry;
    while (at <= len + 1e-9) {
      out.push_back(line[i - 1] + d * static_cast<float>(at / len));
      at += step;
    }
    carry = len - (at - step);
  }
  if ((out.back() - line.back()).norm() > 1e-4f) out.push_back(line.back());
  return out;
}

const std::string& pick(const std::vector<std::string>& options, std::mt19937_64& rng) {
  return options[std::uniform_int_distribution<size_t>(0, options.size() - 1)(rng)];
}

std::string roomWord(const SceneRoom* room) {
  if (!room) return "";
  std::string t = room->type;
  std::replace(t.begin(), t.end(), '_', ' ');
  return t;
}
}  // namespace

namespace {
// What can be seen from a path: an object close to a path point in the object's own room (rooms
// are open rectangles, so nothing but furniture stands between; through a wall does not count).
struct PathSight {
  const SceneAssets& scene;
  const EpisodeGeneratorConfig& config;
  std::vector<Vec3> dense;  ///< points along the path every 0.25 m
  bool seenFrom(const Vec3& p, const SceneObjectBox& o) const {
    const SceneRoom* r = scene.roomAt(p);
    return r && r->name == o.room && horizontalDistanceToBox(p, o) <= config.landmark_m;
  }
  bool nearPath(const SceneObjectBox& o, size_t from, size_t to) const {
    for (size_t i = from; i < to && i < dense.size(); ++i)
      if (seenFrom(dense[i], o)) return true;
    return false;
  }
};

// The first turn of a path that is not straight, or "".
std::string firstTurn(const std::vector<Vec3>& path) {
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const std::string w = turnWord(turnAngle(path, i));
    if (w != "straight") return w;
  }
  return "";
}

// A landmark passed on the way (not in the last quarter, which holds the stop landmark).
const SceneObjectBox* passedLandmark(const PathSight& sight) {
  for (const auto& o : sight.scene.objects)
    if (sight.nearPath(o, 0, sight.dense.size() * 3 / 4)) return &o;
  return nullptr;
}

// The stop landmark: the object nearest the goal within landmark_m.
const SceneObjectBox* stopLandmark(const PathSight& sight, const Vec3& goal) {
  const SceneObjectBox* stop = nullptr;
  double best = sight.config.landmark_m;
  for (const auto& o : sight.scene.objects) {
    const double d = horizontalDistanceToBox(goal, o);
    if (d <= best && sight.seenFrom(goal, o)) {
      best = d;
      stop = &o;
    }
  }
  return stop;
}
}  // namespace

std::string describePath(const SceneAssets& scene, const std::vector<Vec3>& path,
                         const EpisodeGeneratorConfig& config, std::mt19937_64& rng,
                         InstructionFacts* facts) {
  InstructionFacts f;
  std::vector<std::string> sentences;
  const SceneRoom* start_room = scene.roomAt(path.front());
  const SceneRoom* goal_room = scene.roomAt(path.back());
  const PathSight sight{scene, config, resample(path, 0.25)};
  std::string first;
  if (start_room && goal_room != start_room) {
    first = pick({"Walk out of the ", "Leave the ", "Exit the "}, rng) + roomWord(start_room);
    f.rooms.push_back(start_room->type);
  } else {
    first = pick({"Walk forward", "Go ahead", "Start walking"}, rng);
  }
  if (const std::string turn = firstTurn(path); !turn.empty()) {
    first += turn == "around" ? " and turn around" : " and turn " + turn;
    f.turns.push_back(turn);
  }
  sentences.push_back(first + ".");
  const SceneObjectBox* passed = passedLandmark(sight);
  const SceneObjectBox* stop = stopLandmark(sight, path.back());
  if (passed && stop && passed->category == stop->category) passed = nullptr;
  std::string second;
  if (passed) {
    second = pick({"Go past the ", "Walk past the ", "Pass the "}, rng) + passed->category;
    f.landmarks.push_back(passed->category);
  }
  if (goal_room && goal_room != start_room) {
    second += (second.empty() ? pick({"Enter the ", "Go into the "}, rng) : " and enter the ") +
              roomWord(goal_room);
    f.rooms.push_back(goal_room->type);
  }
  if (!second.empty()) {
    second[0] = static_cast<char>(std::toupper(second[0]));
    sentences.push_back(second + ".");
  }
  std::string last;
  if (stop) {
    last =
        pick({"Stop next to the ", "Wait by the ", "Stop in front of the "}, rng) + stop->category;
    f.landmarks.push_back(stop->category);
    if (goal_room) {
      last += " in the " + roomWord(goal_room);
      f.rooms.push_back(goal_room->type);
    }
  } else {
    last = goal_room ? "Stop in the " + roomWord(goal_room) : "Stop there";
    if (goal_room) f.rooms.push_back(goal_room->type);
  }
  sentences.push_back(last + ".");
  std::string text;
  for (const auto& s : sentences) text += (text.empty() ? "" : " ") + s;
  if (facts) *facts = f;
  return text;
}

namespace {
// How many room changes a path makes (walked 0.25 m at a time).
int roomsCrossed(const SceneAssets& scene, const std::vector<Vec3>& path) {
  std::vector<const SceneRoom*> rooms;
  for (const auto& p : resample(path, 0.25)) {
    const SceneRoom* r = scene.roomAt(p);
    if (r && (rooms.empty() || rooms.back() != r)) rooms.push_back(r);
  }
  return static_cast<int>(rooms.size()) - 1;
}

// The navmesh's shortest paths between consecutive viewpoints, joined; empty when a leg has none.
std::vector<Vec3> navmeshWalk(const SceneAssets& scene, const std::vector<Vec3>& path) {
  std::vector<Vec3> walk;
  for (size_t i = 1; i < path.size(); ++i) {
    const auto leg = scene.navmesh->shortestPath(path[i - 1], path[i]);
    if (leg.empty()) return {};
    walk.insert(walk.end(), leg.begin() + (walk.empty() ? 0 : 1), leg.end());
  }
  return walk;
}
}  // namespace

std::vector<Episode> generateEpisodes(const SceneAssets& scene, const data::NavGraph& graph,
                                      const EpisodeGeneratorConfig& config, std::mt19937_64& rng) {
  std::vector<Episode> out;
  const int n = graph.nodeCount();
  if (n < 2) return out;
  const auto adj = graph.adjacency();
  std::set<std::pair<int, int>> used;
  for (int attempt = 0;
       attempt < config.attempts && static_cast<int>(out.size()) < config.episodes_per_scene;
       ++attempt) {
    const int s = std::uniform_int_distribution<int>(0, n - 1)(rng);
    // Dijkstra from s over Euclidean edge lengths, tracking the edge count of each shortest path.
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<int> prev(n, -1), edges(n, 0);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[s] = 0;
    queue.push({0, s});
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (d > dist[u]) continue;
      for (int v : adj[u]) {
        const double nd = d + (graph.positions[v] - graph.positions[u]).norm();
        if (nd < dist[v]) {
          dist[v] = nd;
          prev[v] = u;
          edges[v] = edges[u] + 1;
          queue.push({nd, v});
        }
      }
    }
    std::vector<int> goals;
    for (int g = 0; g < n; ++g)
      if (edges[g] >= config.min_edges && edges[g] <= config.max_edges &&
          dist[g] >= config.min_length_m && dist[g] <= config.max_length_m && !used.count({s, g}))
        goals.push_back(g);
    if (goals.empty()) continue;
    const int g = goals[std::uniform_int_distribution<size_t>(0, goals.size() - 1)(rng)];
    std::vector<int> nodes;
    for (int v = g; v >= 0; v = prev[v]) nodes.push_back(v);
    std::reverse(nodes.begin(), nodes.end());
    std::vector<Vec3> path;
    for (int v : nodes) path.push_back(graph.positions[v]);
    if (config.min_rooms_crossed > 0 && roomsCrossed(scene, path) < config.min_rooms_crossed)
      continue;
    const std::vector<Vec3> walk = navmeshWalk(scene, path);
    if (walk.empty()) continue;
    used.insert({s, g});
    Episode e;
    e.id = scene.scene_id + "_" + std::to_string(out.size());
    e.trajectory_id = static_cast<int64_t>(out.size());
    e.scene_id = scene.scene_id;
    e.start_position = path.front();
    // Face the first viewpoint, as R2R's start headings roughly do.
    const Vec3 first = path[1] - path[0];
    e.start_yaw = std::atan2(-first.x, -first.z);
    e.start_rotation = {0, std::sin(e.start_yaw / 2), 0, std::cos(e.start_yaw / 2)};
    e.goal = path.back();
    e.goal_radius = config.goal_radius_m;
    e.reference_path = path;
    e.gt_locations = resample(walk, config.location_step_m);
    e.geodesic_distance = scene.navmesh->geodesicDistance(e.start_position, e.goal);
    e.gt_forward_steps = static_cast<int>(e.gt_locations.size()) - 1;
    e.instruction = describePath(scene, path, config, rng);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace smartway::nav
