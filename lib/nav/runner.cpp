#include "nav/runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/config.h"
#include "core/cpu_budget.h"
#include "core/errors.h"
#include "core/polar_grid.h"
#include "core/stopwatch.h"
#include "data/baselines.h"
#include "model/panorama_predictor.h"

namespace smartway::nav {
using Clock = core::SteadyClock;
using core::secondsSince;

RunnerConfig RunnerConfig::fromConfig(const core::ConfigSection& s,
                                      const core::ConfigSection& root) {
  using core::Bounds;
  RunnerConfig c;
  c.protocol = s.getEnum("protocol", c.protocol, kProtocolNames);
  // robot runs SmartWay's loop on the robot (runner.h): its rules are smartway's, radius 2.0.
  const bool smartway = c.protocol == Protocol::kSmartway || c.protocol == Protocol::kRobot;
  c.success_radius =
      s.getDouble("success_radius", c.protocol == Protocol::kRobot ? 2.0 : 3.0, Bounds::positive());
  // smartway: MAX_EPISODE_STEPS: 20 (Discrete-Continuous-VLN vlnce_task.yaml:2, Open-Nav
  // vlnce_task_bertidx.yaml:2, the task configs SmartWay-Code's runs name).
  c.max_navigator_steps = s.getInt("max_navigator_steps", smartway ? 20 : c.max_navigator_steps,
                                   Bounds::between(1, 1000));
  // smartway: base_il_trainer.py:470 `if step >=2: a_t_stop = ...`, else no STOP.
  c.stop_from_step = s.getInt("stop_from_step", smartway ? 2 : 0, Bounds::between(0, 1000));
  c.max_actions = s.getInt("max_actions", c.max_actions, Bounds::between(1, 100000));
  c.candidates = s.getEnum("candidates", c.candidates, kCandidateSourceNames);
  c.graph_snap_m = s.getDouble("graph_snap_m", c.graph_snap_m, Bounds::positive());
  // smartway: base_il_trainer.py:558 calls fastdtw; vlnce: VLN-CE's NDTW (measures.py:283, with
  // FDTW: True).
  const bool upstream_dtw = smartway || c.protocol == Protocol::kVlnce;  // smartway covers robot
  c.dtw = s.getEnum("dtw", upstream_dtw ? eval::DtwMethod::kFastdtw : eval::DtwMethod::kExact,
                    eval::kDtwMethodNames);
  c.rig = core::CameraRigConfig::fromConfig(root.section("camera"));
  c.agent = sim::AgentConfig::fromConfig(root.section("agent"));
  return c;
}

eval::MetricRules RunnerConfig::metricRules() const {
  eval::MetricRules r;
  r.dtw = dtw;
  switch (protocol) {
    case Protocol::kSmartway:  // base_il_trainer.py:535-562 over the Position measure
    case Protocol::kRobot:     // the same loop on the robot (runner.h)
      r.success_needs_stop = true;
      r.inclusive = true;
      r.endpoints_only = true;
      r.dtw_drop_repeats = false;
      break;
    case Protocol::kVlnce:  // habitat-lab v0.1.7 Success, VLN-CE OracleSuccess / NDTW
      r.success_needs_stop = true;
      r.inclusive = false;
      r.endpoints_only = false;
      r.dtw_drop_repeats = true;
      break;
    case Protocol::kOpenNav:  // ours (see the header)
      r.success_needs_stop = false;
      r.inclusive = true;
      r.endpoints_only = false;
      r.dtw_drop_repeats = false;
      break;
  }
  return r;
}

namespace {

Candidate towards(const core::Vec3& from, double yaw, const core::Vec3& to, float score) {
  const core::Vec3 rel = to - from;
  return {core::wrapPi(core::bearingOfVector(yaw, rel)), rel.horizontalNorm(), to, score, {}, {}};
}

core::ImageU8 panoramaStrip(const std::vector<core::ImageU8>& views, int px) {
  std::vector<core::ImageU8> small;
  for (const auto& v : views)
    small.push_back(core::resizeImage(v, std::max(1, px * v.width / std::max(1, v.height)), px));
  return core::hconcat(small);
}

std::vector<Candidate> graphCandidates(const SceneAssets& scene, const core::Vec3& at, double yaw,
                                       double snap_m) {
  if (!scene.graph)
    throw core::InputError("candidates: graph, but scene " + scene.scene_id +
                           " has no navigation graph");
  const auto& g = *scene.graph;
  int node = -1;
  double best = snap_m;
  for (int i = 0; i < g.nodeCount(); ++i) {
    const double d = (g.positions[i] - at).horizontalNorm();
    if (d <= best) {
      best = d;
      node = i;
    }
  }
  std::vector<Candidate> out;
  if (node < 0) return out;
  const auto adjacency = g.adjacency();  // a temporary's element would dangle in the loop
  for (int n : adjacency[static_cast<size_t>(node)])
    out.push_back(towards(at, yaw, g.positions[n], 1.f));
  return out;
}

Candidate fromCell(int row, int column, const core::Vec3& at, double yaw, float score) {
  const double bearing = core::wrapPi(core::PolarGrid::bearingRadOfRow(row));
  const double distance = core::PolarGrid::distanceOfColumn(column);
  return {
      bearing, distance, at + core::directionOfBearing(yaw, bearing) * static_cast<float>(distance),
      score,   {},       {}};
}

std::vector<Candidate> baselineCandidates(const core::Heatmap& map, const core::Vec3& at,
                                          double yaw) {
  std::vector<Candidate> out;
  for (int r = 0; r < core::PolarGrid::kRows; ++r)
    for (int c = 0; c < core::PolarGrid::kColumns; ++c)
      if (map[core::cellIndex(r, c)] > 0)
        out.push_back(fromCell(r, c, at, yaw, map[core::cellIndex(r, c)]));
  return out;
}

// The rig's camera at the agent's pose, turned to a clockwise bearing.
sim::CameraPose facing(const core::Vec3& at, double yaw, double bearing_rad,
                       const RunnerConfig& config) {
  return {at + core::Vec3{0.f, static_cast<float>(config.rig.camera_height_m), 0.f},
          yaw - bearing_rad};
}

}  // namespace

std::vector<Candidate> panoramaCandidates(CandidateSource source,
                                          const model::PanoramaPredictor* predictor,
                                          const std::vector<core::ImageU8>& rgb,
                                          const std::vector<core::ImageF32>& depth,
                                          const RunnerConfig& config, const core::Vec3& at,
                                          double yaw, model::PredictionTiming* timing) {
  if (source == CandidateSource::kGraph)
    throw std::logic_error("panoramaCandidates: graph candidates need the scene's graph");
  if (source != CandidateSource::kPredicted) {
    const auto map = source == CandidateSource::kUniform ? data::uniformPriorMap()
                                                         : data::freeSpaceMap(depth, config.rig);
    return baselineCandidates(map, at, yaw);
  }
  if (!predictor)
    throw std::logic_error("panoramaCandidates: predicted candidates need a waypoint predictor");
  std::vector<Candidate> out;
  for (const auto& w : predictor->predict(rgb, depth, timing))
    out.push_back(fromCell(w.row, w.column, at, yaw, w.score));
  return out;
}

namespace {
// Walks a move (turn, then 0.25 m sub-steps with sliding), recording every sub-step; false when
// the vlnce action budget ran out on the way.
bool walk(sim::Agent& agent, double bearing_rad, double distance_m, const RunnerConfig& config,
          EpisodeResult& r, StepRecord& rec, int& forward_steps, int& collided) {
  const double turn_step = core::degToRad(config.agent.turn_angle_deg);
  r.actions += static_cast<int>(std::ceil(std::abs(bearing_rad) / turn_step - 1e-9));
  const bool counted = config.protocol == Protocol::kVlnce;
  if (counted && r.actions >= config.max_actions) {  // turned, no step left
    r.actions = config.max_actions;
    return false;
  }
  for (const auto& s : agent.moveTo(bearing_rad, distance_m)) {
    r.path.push_back(s.position);
    r.path_collided.push_back(s.collided);
    ++rec.sub_steps;
    ++forward_steps;
    ++r.actions;
    if (s.collided) {
      ++rec.collisions;
      ++collided;
    }
    if (counted && r.actions >= config.max_actions) return false;
  }
  return true;
}

// The candidate upstream's index 0 names: the first in ascending clockwise angle.
int firstClockwise(const std::vector<Candidate>& candidates) {
  int best = -1;
  double best_deg = 1e9;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const double deg = clockwiseDegrees(candidates[i].bearing_rad);
    if (deg < best_deg) {
      best_deg = deg;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// The cores a render of `scene` keeps busy, from the run's budget (none without one).
core::CpuBudget::Lease renderCores(const RunnerConfig& config, const SceneAssets& scene,
                                   int priority) {
  return core::CpuBudget::acquireFrom(config.cpu_budget, scene.renderer->threads(), priority);
}
}  // namespace

namespace {
// One episode's walk: the agent, what it recorded so far and the history the navigator sees.
struct EpisodeWalk {
  const RunnerConfig& config;
  sim::Agent agent;
  EpisodeResult r;
  std::vector<HistoryEntry> history;
  int forward_steps = 0, collided = 0;

  bool walkTo(double bearing_rad, double distance_m, StepRecord& rec) {
    return walk(agent, bearing_rad, distance_m, config, r, rec, forward_steps, collided);
  }
  // A move's end: its time, its end on the path; records and history keep numbers, not pictures.
  void endMove(StepRecord& rec, Clock::time_point t) {
    rec.move_s = secondsSince(t);
    r.move_ends.push_back(static_cast<int>(r.path.size()) - 1);
    for (auto& cand : rec.candidates) cand.image = {};
  }
};

// The step's candidates (and the panorama's RGB views, when rendered), with their timings.
std::vector<core::ImageU8> senseCandidates(const SceneAssets& scene,
                                           const model::PanoramaPredictor* predictor,
                                           const RunnerConfig& config, CandidateImages images,
                                           const sim::Agent& agent, StepRecord& rec) {
  const auto t = Clock::now();
  std::vector<core::ImageU8> views;
  if (config.candidates == CandidateSource::kGraph) {
    rec.candidates = graphCandidates(scene, agent.position(), agent.yaw(), config.graph_snap_m);
    if (config.keep_panorama_px > 0 || images == CandidateImages::kNearestView) {
      const auto cores = renderCores(config, scene, kPanoramaPriority);
      views = scene.renderer
                  ->renderPanorama(agent.position(), agent.yaw(), config.rig,
                                   /*with_rgb=*/true, /*with_depth=*/false)
                  .rgb;
    }
    rec.render_s = secondsSince(t);
    return views;
  }
  // RGB only for a model that looks at it (the baselines and depth-only heads do not), a
  // navigator shown the views, or a panorama kept for the report.
  const bool rgb = (config.candidates == CandidateSource::kPredicted && predictor->needsRgb()) ||
                   config.keep_panorama_px > 0 || images == CandidateImages::kNearestView;
  sim::Panorama pano;
  {
    const auto cores = renderCores(config, scene, kPanoramaPriority);
    pano = scene.renderer->renderPanorama(agent.position(), agent.yaw(), config.rig, rgb,
                                          /*with_depth=*/true);
  }
  rec.render_s = secondsSince(t);
  model::PredictionTiming timing;
  rec.candidates = panoramaCandidates(config.candidates, predictor, pano.rgb, pano.depth, config,
                                      agent.position(), agent.yaw(), &timing);
  rec.wait_s = timing.wait_s;
  rec.encode_s = timing.encode_s;
  rec.predict_s = timing.predict_s;
  return std::move(pano.rgb);
}

// Each candidate's picture and object tags, as the navigator asked for them.
void attachImagesAndTags(const SceneAssets& scene, const RunnerConfig& config,
                         CandidateImages images, const Tagger* tagger, const sim::Agent& agent,
                         const std::vector<core::ImageU8>& views, StepRecord& rec) {
  const int view_count = config.rig.num_views;
  // Where each candidate is seen from: its exact bearing, or the nearest fixed view's.
  auto lookBearing = [&](const Candidate& cand) {
    return images == CandidateImages::kNearestView
               ? nearestView(cand.bearing_rad, view_count) * 2 * core::kPi / view_count
               : cand.bearing_rad;
  };
  auto t = Clock::now();
  const bool renders_images =
      images == CandidateImages::kFacing || (tagger && tagger->needsImage());
  // Held until this returns: the navigator's wait that follows holds no core.
  const auto cores = renders_images || tagger ? renderCores(config, scene, kCandidateImagesPriority)
                                              : core::CpuBudget::Lease();
  if (images == CandidateImages::kNearestView) {
    for (auto& cand : rec.candidates)
      cand.image = views.at(static_cast<size_t>(nearestView(cand.bearing_rad, view_count)));
  } else if (renders_images) {
    for (auto& cand : rec.candidates)
      cand.image = scene.renderer->renderRgb(
          facing(agent.position(), agent.yaw(), cand.bearing_rad, config), config.rig.rgb);
  }
  rec.images_s = secondsSince(t);
  t = Clock::now();
  if (tagger)
    for (auto& cand : rec.candidates)
      cand.tags =
          tagger->tags({&scene, facing(agent.position(), agent.yaw(), lookBearing(cand), config),
                        config.rig.rgb.hfov_deg, cand.image.empty() ? nullptr : &cand.image});
  rec.tag_s = secondsSince(t);
}

// SmartWay's blind backtrack: a pseudo candidate at angle pi and the last move's distance.
bool reverseMove(EpisodeWalk& w, StepRecord& rec) {
  const auto t = Clock::now();
  const double distance = w.history.back().chosen.distance_m;
  const bool in_budget = w.walkTo(core::kPi, distance, rec);
  w.endMove(rec, t);
  rec.backtrack_target = w.agent.position();
  w.history.push_back({rec.position,
                       rec.yaw,
                       {core::kPi, distance, w.agent.position(), 0.f, {}, {}},
                       w.agent.position(),
                       true});
  return in_budget;
}

// Our exact backtrack: the navmesh's shortest path to an earlier viewpoint, then facing away
// from where the agent was.
bool backtrackMove(EpisodeWalk& w, const sim::NavMesh& navmesh, StepRecord& rec) {
  const auto t = Clock::now();
  const core::Vec3 from = w.agent.position();
  rec.backtrack_target = w.history[static_cast<size_t>(rec.decision.backtrack_to)].position;
  const auto corners = navmesh.shortestPath(from, rec.backtrack_target);
  bool in_budget = true;
  for (size_t k = 1; k < corners.size() && in_budget; ++k) {
    const Candidate leg = towards(w.agent.position(), w.agent.yaw(), corners[k], 0.f);
    in_budget = w.walkTo(leg.bearing_rad, leg.distance_m, rec);
  }
  const core::Vec3 away = rec.backtrack_target - from;
  if (in_budget && away.horizontalNorm() > 1e-3) {
    const double turn = core::wrapPi(core::bearingOfVector(w.agent.yaw(), away));
    const double turn_step = core::degToRad(w.config.agent.turn_angle_deg);
    w.r.actions += static_cast<int>(std::ceil(std::abs(turn) / turn_step - 1e-9));
    w.agent.reset(w.agent.position(), w.agent.yaw() - turn);
  }
  w.endMove(rec, t);
  w.history.push_back({rec.position, rec.yaw, towards(from, rec.yaw, rec.backtrack_target, 0.f),
                       w.agent.position(), true});
  return in_budget;
}

// A move to the chosen candidate.
bool candidateMove(EpisodeWalk& w, StepRecord& rec) {
  const auto t = Clock::now();
  const Candidate& c = rec.candidates[static_cast<size_t>(rec.decision.candidate)];
  const bool in_budget = w.walkTo(c.bearing_rad, c.distance_m, rec);
  w.endMove(rec, t);
  w.history.push_back({rec.position, rec.yaw, c, w.agent.position(), false});
  return in_budget;
}

// The geodesic distance to the goal of every path position. A point the navmesh cannot route
// from (a goal on another island) falls back to the straight-line distance, so NE stays a number.
std::vector<double> distancesToGoal(const std::vector<core::Vec3>& path, const Episode& episode,
                                    const sim::NavMesh& navmesh) {
  std::vector<double> out;
  for (const auto& p : path) {
    const double d = navmesh.geodesicDistance(p, episode.goal);
    out.push_back(std::isfinite(d) ? d : (episode.goal - p).norm());
  }
  return out;
}

// The protocol's metrics of the walked path (w.r.path_distance filled).
eval::VlnEpisodeMetrics episodeMetrics(const EpisodeWalk& w, const Episode& episode) {
  const RunnerConfig& config = w.config;
  eval::VlnEpisodeInput in;
  in.path = w.r.path;
  in.distance_to_goal = w.r.path_distance;
  in.move_ends = w.r.move_ends;
  in.reference = episode.gt_locations.empty() ? episode.reference_path : episode.gt_locations;
  // smartway (`gt_length = distance[0]`) and vlnce (habitat's SPL) take d0 at reset; opennav the
  // episode file's.
  const bool d0_at_reset = config.protocol == Protocol::kSmartway ||
                           config.protocol == Protocol::kRobot ||
                           config.protocol == Protocol::kVlnce;
  in.start_distance = !d0_at_reset && episode.geodesic_distance > 0 ? episode.geodesic_distance
                                                                    : in.distance_to_goal.front();
  in.success_radius = config.success_radius;
  in.stop_called = w.r.stop_called;
  in.forward_steps = w.forward_steps;
  in.collided_steps = w.collided;
  const auto moves = std::count_if(w.r.steps.begin(), w.r.steps.end(), [](const StepRecord& s) {
    return s.decision.kind != Decision::Kind::kStop;
  });
  in.steps_taken =
      eval::stepsTaken(config.protocol, w.r.actions, static_cast<int>(moves), w.r.stop_called);
  return eval::vlnEpisodeMetrics(in, config.metricRules());
}
// Carries out a step's decision and records the step; false when the episode ends (a STOP, a
// decision that names nothing, which ends it with a STOP, or the budget spent).
bool executeDecision(EpisodeWalk& w, const sim::NavMesh& navmesh, StepRecord& rec) {
  const Decision& d = rec.decision;
  bool in_budget;
  if (d.kind == Decision::Kind::kReverse && !w.history.empty()) {
    in_budget = reverseMove(w, rec);
  } else if (d.kind == Decision::Kind::kBacktrack && d.backtrack_to >= 0 &&
             d.backtrack_to < static_cast<int>(w.history.size())) {
    in_budget = backtrackMove(w, navmesh, rec);
  } else if (d.kind == Decision::Kind::kMove && d.candidate >= 0 &&
             d.candidate < static_cast<int>(rec.candidates.size())) {
    in_budget = candidateMove(w, rec);
  } else {
    rec.decision = Decision{};
    w.r.stop_called = true;
    w.r.actions += 1;
    in_budget = false;
  }
  w.r.steps.push_back(rec);
  return in_budget;
}
}  // namespace

EpisodeResult runEpisode(const Episode& episode, const SceneAssets& scene,
                         const model::PanoramaPredictor* predictor, Navigator& navigator,
                         const RunnerConfig& config) {
  const auto start = Clock::now();
  if (config.candidates == CandidateSource::kPredicted && !predictor)
    throw std::logic_error("runEpisode: predicted candidates need a waypoint predictor");
  const sim::NavMesh& navmesh = *scene.navmesh;
  EpisodeWalk w{config, sim::Agent(navmesh, config.agent), {}, {}};
  const auto snapped = navmesh.snap(episode.start_position);
  if (!snapped || (*snapped - episode.start_position).horizontalNorm() > 0.5f) {
    const core::Vec3& p = episode.start_position;
    throw core::InputError(
        fmt::format("the start position ({:.2f}, {:.2f}, {:.2f}) is off the navmesh of {} ({})",
                    p.x, p.y, p.z, scene.scene_id,
                    snapped ? fmt::format("its nearest walkable point is {:.2f} m away",
                                          (*snapped - p).horizontalNorm())
                            : std::string("no walkable point near it")));
  }
  w.agent.reset(*snapped, episode.start_yaw);
  navigator.beginEpisode(episode, scene, config.success_radius);
  EpisodeResult& r = w.r;
  r.episode_id = episode.id;
  r.scene_id = episode.scene_id;
  r.path.push_back(w.agent.position());
  r.path_collided.push_back(false);
  const NavigatorNeeds& needs = navigator.needs();
  if (needs.tags && !config.tagger)
    throw std::logic_error("runEpisode: the " + navigator.name() +
                           " navigator needs tags: set RunnerConfig::tagger");
  const CandidateImages images = needs.images;
  const Tagger* tagger = needs.tags ? config.tagger : nullptr;
  const std::vector<HistoryEntry> no_history;
  for (int step = 0;; ++step) {
    const bool budget_left = config.protocol == Protocol::kVlnce
                                 ? r.actions < config.max_actions
                                 : step < config.max_navigator_steps;
    if (!budget_left) break;
    StepRecord rec;
    rec.position = w.agent.position();
    rec.yaw = w.agent.yaw();
    const auto views = senseCandidates(scene, predictor, config, images, w.agent, rec);
    if (config.keep_panorama_px > 0) rec.panorama = panoramaStrip(views, config.keep_panorama_px);
    attachImagesAndTags(scene, config, images, tagger, w.agent, views, rec);
    const auto t = Clock::now();
    const Observation obs{step,
                          w.agent.position(),
                          w.agent.yaw(),
                          episode.instruction,
                          rec.candidates,
                          needs.history ? w.history : no_history,
                          step >= config.stop_from_step};
    if (obs.candidates.empty()) {
      // Nowhere to go: the episode ends; a STOP only where the protocol takes one now.
      r.stop_called = obs.stop_allowed;
      r.actions += obs.stop_allowed;
      r.steps.push_back(rec);
      break;
    }
    rec.decision = navigator.decide(obs);
    rec.navigate_s = secondsSince(t);
    if (rec.decision.kind == Decision::Kind::kStop && !obs.stop_allowed)
      rec.decision = {Decision::Kind::kMove, firstClockwise(rec.candidates),
                      -1};  // upstream's index 0 (ours for offline navigators)
    if (!executeDecision(w, navmesh, rec)) break;
  }
  r.path_distance = distancesToGoal(r.path, episode, navmesh);
  r.metrics = episodeMetrics(w, episode);
  r.navigator = navigator.episodeStats();
  r.seconds = secondsSince(start);
  return r;
}

}  // namespace smartway::nav
