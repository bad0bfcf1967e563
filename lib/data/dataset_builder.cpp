#include "data/dataset_builder.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "data/visualize.h"
#include "data/waypoint_store.h"
#include "sim/glb_writer.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace smartway::data {
namespace fs = std::filesystem;

const std::vector<std::string>& splitNames() {
  static const std::vector<std::string> names = {"train", "val_seen", "val_unseen"};
  return names;
}

DatasetConfig DatasetConfig::fromConfig(const core::ConfigSection& root) {
  using core::Bounds;
  DatasetConfig c;
  c.camera = core::CameraRigConfig::fromConfig(root.section("camera"));
  c.house = sim::HouseGeneratorConfig::fromConfig(root.section("house"));
  c.navmesh = sim::NavMeshConfig::fromConfig(root.section("navmesh"));
  c.graph = NavGraphConfig::fromConfig(root.section("graph"));
  c.targets = TargetConfig::fromConfig(root.section("targets"));
  c.val_seen_fraction =
      root.getDouble("val_seen_fraction", c.val_seen_fraction, Bounds::between(0, 0.99));
  c.seed = static_cast<uint64_t>(root.getInt("seed", 0, Bounds::atLeast(0)));
  c.vis_samples = root.getInt("vis_samples", c.vis_samples, Bounds::between(0, 10000));
  const auto procedural = root.section("procedural");
  if (!procedural.keys().empty() || root.has("procedural")) {
    c.procedural.clear();
    for (const auto& split : procedural.keys()) {
      if (split != "train" && split != "val_unseen")
        procedural.fail(
            split,
            "procedural houses go to 'train' or 'val_unseen' (val_seen comes from train scenes)");
      const auto s = procedural.section(split);
      c.procedural.push_back({split, s.getInt("count", 0, Bounds::between(0, 100000)),
                              static_cast<uint64_t>(s.getInt("seed", 0, Bounds::atLeast(0)))});
    }
  }
  const auto scenes = root.section("scenes");
  for (const auto& name : scenes.keys()) {
    const auto s = scenes.section(name);
    SceneSource src;
    src.split = s.getChoice("split", "train", {"train", "val_unseen"});
    src.path = s.requireString("path");
    src.up_axis = s.getEnum("up_axis", src.up_axis, sim::kUpAxisNames);
    src.graph = s.getString("graph", "");
    src.scan = s.getString("scan", name);
    c.scenes.push_back(src);
  }
  return c;
}

namespace {

struct SceneJob {
  std::string split, name;
  bool procedural = true;
  uint64_t seed = 0;
  SceneSource source;
};

// Stable per-viewpoint hash, so val_seen membership does not depend on visiting order.
uint64_t hashId(const std::string& s) { return core::Fnv1a64().add(s).value(); }

}  // namespace

namespace {

std::vector<SceneJob> sceneJobs(const DatasetConfig& config) {
  std::vector<SceneJob> jobs;
  for (const auto& p : config.procedural)
    for (int i = 0; i < p.count; ++i)
      jobs.push_back({p.split, sim::houseName(p.seed + i), true, p.seed + i, {}});
  for (const auto& s : config.scenes) {
    if (!fs::exists(s.path)) throw core::InputError("scene file not found: " + s.path);
    jobs.push_back(
        {s.split, s.scan.empty() ? fs::path(s.path).stem().string() : s.scan, false, 0, s});
  }
  if (jobs.empty())
    throw core::InputError("no scenes: set procedural.<split>.count or list scenes");
  return jobs;
}

// The target settings every shard records (a reader can tell how its targets were made).
std::string targetsJson(const TargetConfig& targets) {
  return nlohmann::json{{"cwp_compat", targets.cwp_compat},
                        {"peak", targets.peak},
                        {"min_masked_peak", targets.min_masked_peak},
                        {"occupancy_min_height_m", targets.occupancy_min_height_m},
                        {"occupancy_max_height_m", targets.occupancy_max_height_m}}
      .dump();
}

// One scene's walkable world: its mesh, navmesh and navigation graph (a procedural house's
// files are written beside the dataset).
struct SceneWorld {
  sim::Scene scene;
  std::optional<sim::NavMesh> navmesh;
  NavGraph graph;
};
SceneWorld loadSceneWorld(const SceneJob& job, const DatasetConfig& config,
                          const sim::HouseGenerator& generator, const fs::path& out_dir,
                          std::mt19937_64& rng) {
  SceneWorld w;
  if (job.procedural) {
    const sim::House house = generator.generate(job.seed, job.name);
    w.scene = house.scene;
    w.navmesh.emplace(sim::NavMesh::build(w.scene, config.navmesh));
    sim::writeHouseFiles(out_dir / "scenes", house, *w.navmesh);
  } else {
    w.scene = sim::loadScene(job.source.path, {job.source.up_axis, 1.0});
    w.navmesh.emplace(sim::sceneNavMesh(w.scene, job.source.path, config.navmesh));
  }
  if (!job.procedural && !job.source.graph.empty()) {
    auto graphs = readNavGraphs(job.source.graph);
    auto it = graphs.find(job.name);
    if (it == graphs.end())
      throw core::InputError("graph " + job.source.graph + " has no scan '" + job.name + "'");
    w.graph = it->second;
  } else {
    w.graph = buildNavGraph(*w.navmesh, job.name, config.graph, rng);
  }
  writeNavGraphs(out_dir / "graphs" / (job.name + ".json"), {w.graph});
  return w;
}

// The sample of a viewpoint seen at `yaw`, or nullopt (counted in `stats`) when its target has
// no peak left.
std::optional<WaypointSample> viewpointSample(const SceneWorld& w, const sim::Renderer& renderer,
                                              int node, double yaw,
                                              const std::vector<std::vector<int>>& adjacency,
                                              const DatasetConfig& config, DatasetStats& stats) {
  const Vec3 source = w.graph.positions[node];
  std::vector<Vec3> neighbours;
  for (int n : adjacency[node]) neighbours.push_back(w.graph.positions[n]);
  WaypointSample sample;
  sample.target = groundTruthHeatmap(source, yaw, neighbours, config.targets);
  if (*std::max_element(sample.target.begin(), sample.target.end()) <= 0.f) {
    ++stats.dropped_no_target;
    return std::nullopt;
  }
  sample.obstacle = obstacleMapFromReach(probeReach(*w.navmesh, source, yaw));
  if (!applyObstacleFirst(sample.target, sample.obstacle, config.targets)) {
    ++stats.dropped_low_peak;
    return std::nullopt;
  }
  auto pano = renderer.renderPanorama(source, yaw, config.camera);
  sample.occupancy =
      occupancyFromDistances(obstacleDistances(pano.depth, config.camera, config.targets));
  for (auto& d : pano.depth) sim::encodeDepth(d, config.camera.depth);
  sample.rgb = std::move(pano.rgb);
  sample.depth = std::move(pano.depth);
  sample.viewpoint_id = w.graph.ids[node];
  sample.position = source;
  sample.yaw = static_cast<float>(yaw);
  sample.neighbours = std::move(neighbours);
  return sample;
}

// One scene's samples into its shard (train: its val_seen share into a val_seen shard).
void buildSceneShard(const SceneJob& job, const DatasetConfig& config, const fs::path& out_dir,
                     int threads, const sim::HouseGenerator& generator,
                     const std::string& targets_json, DatasetStats& stats, int& vis_written) {
  std::mt19937_64 rng(config.seed * 1000003ull + hashId(job.name));
  const SceneWorld w = loadSceneWorld(job, config, generator, out_dir, rng);
  const sim::Renderer renderer(w.scene, {threads});
  WaypointWriter writer(out_dir / "shards" / job.split / (job.name + ".h5"), config.camera,
                        targets_json);
  std::optional<WaypointWriter> seen;
  if (job.split == "train")
    seen.emplace(out_dir / "shards" / "val_seen" / (job.name + ".h5"), config.camera, targets_json);
  const auto adjacency = w.graph.adjacency();
  std::uniform_real_distribution<double> yaw_dist(0.0, 2 * core::kPi);
  for (int node = 0; node < w.graph.nodeCount(); ++node) {
    ++stats.viewpoints;
    const double yaw = yaw_dist(rng);
    auto sample = viewpointSample(w, renderer, node, yaw, adjacency, config, stats);
    if (!sample) continue;
    sample->scene_id = job.name;
    if (vis_written < config.vis_samples) {
      core::writePng(out_dir / "vis" / (sample->viewpoint_id + ".png"), sampleOverview(*sample));
      ++vis_written;
    }
    const bool to_seen =
        seen && (hashId(sample->viewpoint_id) % 10000) < config.val_seen_fraction * 10000;
    (to_seen ? *seen : writer).append(*sample);
    ++stats.kept;
  }
  writer.commit();
  if (seen) seen->commit();
  ++stats.scenes;
  spdlog::info("{} ({}): {} viewpoints, {} edges, {} samples", job.name, job.split,
               w.graph.nodeCount(), w.graph.edges.size(),
               writer.size() + (seen ? seen->size() : 0));
}

// Merges the shards of each split into DIR/<split>.h5.
void mergeShards(const std::vector<SceneJob>& jobs, const DatasetConfig& config,
                 const fs::path& out_dir, const std::string& targets_json, DatasetStats& stats) {
  for (const auto& split : splitNames()) {
    std::vector<fs::path> shards;
    for (const auto& job : jobs) {
      const fs::path p = out_dir / "shards" / split / (job.name + ".h5");
      if (fs::exists(p)) shards.push_back(p);
    }
    if (shards.empty()) continue;
    WaypointWriter merged(out_dir / (split + ".h5"), config.camera, targets_json);
    int64_t waypoints = 0;
    for (const auto& p : shards) {
      const WaypointReader reader(p);
      if (reader.rig() != config.camera)
        throw core::InputError("shard " + p.string() +
                               " was rendered with another camera rig; delete " +
                               (out_dir / "shards").string() + " to rebuild");
      for (int64_t i = 0; i < reader.size(); ++i) {
        auto sample = reader.read(i);
        waypoints += static_cast<int64_t>(sample.neighbours.size());
        merged.append(sample);
      }
    }
    stats.samples_per_split[split] = merged.size();
    stats.waypoints_per_viewpoint[split] =
        merged.size() ? static_cast<double>(waypoints) / merged.size() : 0.0;
    merged.commit();
  }
}

// The graphs' size and mean degree over every scene.
void addGraphStats(const std::vector<SceneJob>& jobs, const fs::path& out_dir,
                   DatasetStats& stats) {
  for (const auto& job : jobs) {
    const fs::path p = out_dir / "graphs" / (job.name + ".json");
    if (!fs::exists(p)) continue;
    for (const auto& [scan, g] : readNavGraphs(p)) {
      stats.graph_viewpoints += g.nodeCount();
      stats.graph_edges += static_cast<int64_t>(g.edges.size());
    }
  }
  stats.graph_mean_degree =
      stats.graph_viewpoints ? 2.0 * static_cast<double>(stats.graph_edges) / stats.graph_viewpoints
                             : 0.0;
}

}  // namespace

core::ResultSettingsOptions datasetResultSettings(const DatasetConfig& config) {
  core::ResultSettingsOptions o;
  o.results_file = "shards";
  o.free_keys = {"threads", "vis_samples", "procedural.train.count", "procedural.val_unseen.count"};
  for (const auto& [scan, file] : listedSceneNavMeshFiles(config))
    o.content_files["navmesh of " + scan] = file;
  return o;
}

std::map<std::string, fs::path> listedSceneNavMeshFiles(const DatasetConfig& config) {
  std::map<std::string, fs::path> files;
  for (const auto& job : sceneJobs(config))
    if (!job.procedural) files[job.name] = sim::navMeshFileOf(job.source.path);
  return files;
}

DatasetStats buildWaypointDataset(const DatasetConfig& config, const fs::path& out_dir,
                                  int threads) {
  const auto start = core::SteadyClock::now();
  DatasetStats stats;
  const std::vector<SceneJob> jobs = sceneJobs(config);
  for (const auto& [scan, file] : listedSceneNavMeshFiles(config))
    sim::checkNavMeshFile(file, scan);
  const std::string targets_json = targetsJson(config.targets);
  const sim::HouseGenerator generator(config.house);
  int vis_written = 0;
  core::Progress progress("build_waypoint_data", static_cast<int64_t>(jobs.size()), "scene", 5.0);
  for (const auto& job : jobs) {
    const fs::path shard = out_dir / "shards" / job.split / (job.name + ".h5");
    const fs::path seen_shard = out_dir / "shards" / "val_seen" / (job.name + ".h5");
    if (fs::exists(shard) && (job.split != "train" || fs::exists(seen_shard))) {
      ++stats.scenes_skipped;  // built before a kill: resume after it
    } else {
      buildSceneShard(job, config, out_dir, threads, generator, targets_json, stats, vis_written);
    }
    progress.advance();
  }
  progress.finish();
  mergeShards(jobs, config, out_dir, targets_json, stats);
  addGraphStats(jobs, out_dir, stats);
  stats.seconds = core::secondsSince(start);
  return stats;
}

}  // namespace smartway::data
