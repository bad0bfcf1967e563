#include "nav/runner.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/config.h"
#include "core/errors.h"
#include "core/polar_grid.h"
#include "data/baselines.h"
#include "model/waypoint_model.h"

namespace smartway::nav {
using Clock = std::chrono::steady_clock;

const char* protocolName(Protocol p) {
  switch (p) {
    case Protocol::kVlnce: return "vlnce";
    case Protocol::kOpenNav: return "opennav";
    case Protocol::kRobot: return "robot";
  }
  return "?";
}

const char* candidateSourceName(CandidateSource s) {
  switch (s) {
    case CandidateSource::kPredicted: return "predicted";
    case CandidateSource::kGraph: return "graph";
    case CandidateSource::kUniform: return "uniform";
    case CandidateSource::kFreeSpace: return "free_space";
  }
  return "?";
}

RunnerConfig RunnerConfig::fromConfig(const core::ConfigSection& s, const core::ConfigSection& root) {
  using core::Bounds;
  RunnerConfig c;
  const auto protocol = s.getChoice("protocol", "opennav", {"vlnce", "opennav", "robot"});
  c.protocol = protocol == "vlnce" ? Protocol::kVlnce : protocol == "robot" ? Protocol::kRobot : Protocol::kOpenNav;
  c.success_radius = s.getDouble("success_radius", c.protocol == Protocol::kRobot ? 2.0 : 3.0, Bounds::positive());
  c.max_navigator_steps = s.getInt("max_navigator_steps", c.max_navigator_steps, Bounds::between(1, 1000));
  c.max_actions = s.getInt("max_actions", c.max_actions, Bounds::between(1, 100000));
  const auto source = s.getChoice("candidates", "predicted", {"predicted", "graph", "uniform", "free_space"});
  for (auto cs : {CandidateSource::kPredicted, CandidateSource::kGraph, CandidateSource::kUniform, CandidateSource::kFreeSpace})
    if (source == candidateSourceName(cs)) c.candidates = cs;
  c.graph_snap_m = s.getDouble("graph_snap_m", c.graph_snap_m, Bounds::positive());
  c.dtw = s.getChoice("dtw", "exact", {"exact", "fast"}) == "fast" ? eval::DtwMethod::kFast : eval::DtwMethod::kExact;
  c.rig = core::CameraRigConfig::fromConfig(root.section("camera"));
  c.agent = sim::AgentConfig::fromConfig(root.section("agent"));
  return c;
}

namespace {
double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

Candidate towards(const core::Vec3& from, double yaw, const core::Vec3& to, float score) {
  const core::Vec3 rel = to - from;
  return {core::wrapPi(core::bearingOfVector(yaw, rel)), rel.horizontalNorm(), to, score, {}, {}};
}

core::ImageU8 panoramaStrip(const std::vector<core::ImageU8>& views, int px) {
  std::vector<core::ImageU8> small;
  for (const auto& v : views) small.push_back(core::resizeImage(v, std::max(1, px * v.width / std::max(1, v.height)), px));
  return core::hconcat(small);
}

std::vector<Candidate> graphCandidates(const SceneAssets& scene, const core::Vec3& at, double yaw, double snap_m) {
  if (!scene.graph) throw core::InputError("candidates: graph, but scene " + scene.scene_id + " has no navigation graph");
  const auto& g = *scene.graph;
  int node = -1;
  double best = snap_m;
  for (int i = 0; i < g.nodeCount(); ++i) {
    const double d = (g.positions[i] - at).horizontalNorm();
    if (d <= best) best = d, node = i;
  }
  std::vector<Candidate> out;
  if (node < 0) return out;
  const auto adjacency = g.adjacency();  // a temporary's element would dangle in the loop
  for (int n : adjacency[static_cast<size_t>(node)]) out.push_back(towards(at, yaw, g.positions[n], 1.f));
  return out;
}

Candidate fromCell(int row, int column, const core::Vec3& at, double yaw, float score) {
  const double bearing = core::wrapPi(core::PolarGrid::bearingRadOfRow(row));
  const double distance = core::PolarGrid::distanceOfColumn(column);
  return {bearing, distance, at + core::directionOfBearing(yaw, bearing) * static_cast<float>(distance), score, {}, {}};
}

std::vector<Candidate> baselineCandidates(const core::Heatmap& map, const core::Vec3& at, double yaw) {
  std::vector<Candidate> out;
  for (int r = 0; r < core::PolarGrid::kRows; ++r)
    for (int c = 0; c < core::PolarGrid::kColumns; ++c)
      if (map[core::cellIndex(r, c)] > 0) out.push_back(fromCell(r, c, at, yaw, map[core::cellIndex(r, c)]));
  return out;
}

// The rig's camera at the agent's pose, turned to face a candidate.
sim::CameraPose facing(const core::Vec3& at, double yaw, const Candidate& c, const RunnerConfig& config) {
  return {at + core::Vec3{0.f, static_cast<float>(config.rig.camera_height_m), 0.f}, yaw - c.bearing_rad};
}

}  // namespace

std::vector<Candidate> panoramaCandidates(CandidateSource source, const model::WaypointModel* model,
                                          const std::vector<core::ImageU8>& rgb, const std::vector<core::ImageF32>& depth,
                                          const RunnerConfig& config, const core::Vec3& at, double yaw, double* encode_s,
                                          double* predict_s) {
  if (source == CandidateSource::kGraph) throw std::logic_error("panoramaCandidates: graph candidates need the scene's graph");
  if (source != CandidateSource::kPredicted) {
    const auto map = source == CandidateSource::kUniform ? data::uniformPriorMap() : data::freeSpaceMap(depth, config.rig);
    return baselineCandidates(map, at, yaw);
  }
  if (!model) throw std::logic_error("panoramaCandidates: predicted candidates need a waypoint model");
  auto t0 = Clock::now();
  torch::NoGradGuard no_grad;
  const auto input = model::panoramaTensors(rgb, depth,
                                            config.resize_to_encoder_input ? std::optional(model->inputSize()) : std::nullopt);
  const auto features = model->encode(input.rgb, input.depth);
  if (encode_s) *encode_s += seconds(t0);
  t0 = Clock::now();
  const auto logits = model->predict(features);
  std::vector<Candidate> out;
  for (const auto& w : model->waypoints(logits[0])) out.push_back(fromCell(w.row, w.column, at, yaw, w.score));
  if (predict_s) *predict_s += seconds(t0);
  return out;
}

EpisodeResult runEpisode(const Episode& episode, const SceneAssets& scene, const model::WaypointModel* model,
                         Navigator& navigator, const RunnerConfig& config) {
  const auto start = Clock::now();
  if (config.candidates == CandidateSource::kPredicted && !model)
    throw std::logic_error("runEpisode: predicted candidates need a waypoint model");
  const sim::NavMesh& navmesh = *scene.navmesh;
  sim::Agent agent(navmesh, config.agent);
  const auto snapped = navmesh.snap(episode.start_position);
  if (!snapped || (*snapped - episode.start_position).horizontalNorm() > 0.5f)
    throw core::InputError("episode " + episode.id + ": the start position is off the navmesh of " + scene.scene_id);
  agent.reset(*snapped, episode.start_yaw);
  navigator.beginEpisode(episode, scene, config.success_radius);

  EpisodeResult r;
  r.episode_id = episode.id;
  r.scene_id = episode.scene_id;
  r.path.push_back(agent.position());
  r.path_collided.push_back(false);
  int forward_steps = 0, collided = 0;
  std::vector<HistoryEntry> history;
  const double turn_step = core::degToRad(config.agent.turn_angle_deg);
  for (int step = 0;; ++step) {
    const bool budget_left = config.protocol == Protocol::kVlnce ? r.actions < config.max_actions
                                                                 : step < config.max_navigator_steps;
    if (!budget_left) break;
    StepRecord rec;
    rec.position = agent.position();
    rec.yaw = agent.yaw();
    auto t = Clock::now();
    if (config.candidates == CandidateSource::kGraph) {
      rec.candidates = graphCandidates(scene, agent.position(), agent.yaw(), config.graph_snap_m);
      if (config.keep_panorama_px > 0)
        rec.panorama = panoramaStrip(scene.renderer->renderPanorama(agent.position(), agent.yaw(), config.rig, true, false).rgb,
                                     config.keep_panorama_px);
    } else {
      // RGB only for a model that looks at it (the baselines and depth-only heads do not) or a
      // panorama kept for the report.
      const bool rgb = (config.candidates == CandidateSource::kPredicted && model->rgbEncoder() != nullptr) ||
                       config.keep_panorama_px > 0;
      const auto pano = scene.renderer->renderPanorama(agent.position(), agent.yaw(), config.rig, rgb, true);
      rec.render_s = seconds(t);
      if (config.keep_panorama_px > 0) rec.panorama = panoramaStrip(pano.rgb, config.keep_panorama_px);
      rec.candidates = panoramaCandidates(config.candidates, model, pano.rgb, pano.depth, config, agent.position(),
                                          agent.yaw(), &rec.encode_s, &rec.predict_s);
    }
    const Tagger* tagger = navigator.tagger();
    if (navigator.wantsImages() || (tagger && tagger->needsImage())) {
      t = Clock::now();
      for (auto& cand : rec.candidates)
        cand.image = scene.renderer->renderRgb(facing(agent.position(), agent.yaw(), cand, config), config.rig.rgb);
      rec.render_s += seconds(t);
    }
    if (tagger) {
      t = Clock::now();
      for (auto& cand : rec.candidates)
        cand.tags = tagger->tags({&scene, facing(agent.position(), agent.yaw(), cand, config), config.rig.rgb.hfov_deg,
                                  cand.image.empty() ? nullptr : &cand.image});
      rec.render_s += seconds(t);
    }
    t = Clock::now();
    Observation obs{step, agent.position(), agent.yaw(), episode.instruction, rec.candidates, history};
    rec.decision = obs.candidates.empty() ? Decision{} : navigator.decide(obs);
    rec.navigate_s = seconds(t);
    if (rec.decision.kind == Decision::Kind::kBacktrack && rec.decision.backtrack_to >= 0 &&
        rec.decision.backtrack_to < static_cast<int>(history.size())) {
      t = Clock::now();
      const core::Vec3 from = agent.position();
      rec.backtrack_target = history[static_cast<size_t>(rec.decision.backtrack_to)].position;
      const auto corners = navmesh.shortestPath(from, rec.backtrack_target);
      bool out_of_budget = false;
      for (size_t k = 1; k < corners.size() && !out_of_budget; ++k) {
        const Candidate leg = towards(agent.position(), agent.yaw(), corners[k], 0.f);
        r.actions += static_cast<int>(std::ceil(std::abs(leg.bearing_rad) / turn_step - 1e-9));
        for (const auto& s : agent.moveTo(leg.bearing_rad, leg.distance_m)) {
          r.path.push_back(s.position);
          r.path_collided.push_back(s.collided);
          ++rec.sub_steps, ++forward_steps, ++r.actions;
          if (s.collided) ++rec.collisions, ++collided;
          if (config.protocol == Protocol::kVlnce && r.actions >= config.max_actions) out_of_budget = true;
          if (out_of_budget) break;
        }
      }
      // Face away from where the agent was: along the way it came back.
      const core::Vec3 away = rec.backtrack_target - from;
      if (away.horizontalNorm() > 1e-3) {
        const double turn = core::wrapPi(core::bearingOfVector(agent.yaw(), away));
        r.actions += static_cast<int>(std::ceil(std::abs(turn) / turn_step - 1e-9));
        agent.reset(agent.position(), agent.yaw() - turn);
      }
      rec.move_s = seconds(t);
      for (auto& cand : rec.candidates) cand.image = {};
      HistoryEntry entry{rec.position, rec.yaw, towards(from, rec.yaw, rec.backtrack_target, 0.f), agent.position(), true};
      history.push_back(entry);
      r.steps.push_back(rec);
      if (out_of_budget) break;
      continue;
    }
    if (rec.decision.kind != Decision::Kind::kMove || rec.decision.candidate < 0 ||
        rec.decision.candidate >= static_cast<int>(rec.candidates.size())) {
      rec.decision = Decision{};
      r.stop_called = true;
      r.actions += 1;
      r.steps.push_back(rec);
      break;
    }
    t = Clock::now();
    const Candidate& c = rec.candidates[static_cast<size_t>(rec.decision.candidate)];
    r.actions += static_cast<int>(std::ceil(std::abs(c.bearing_rad) / turn_step - 1e-9));
    if (config.protocol == Protocol::kVlnce && r.actions >= config.max_actions) {  // turned, no step left
      r.actions = config.max_actions;
      r.steps.push_back(rec);
      break;
    }
    for (const auto& s : agent.moveTo(c.bearing_rad, c.distance_m)) {
      r.path.push_back(s.position);
      r.path_collided.push_back(s.collided);
      ++rec.sub_steps, ++forward_steps, ++r.actions;
      if (s.collided) ++rec.collisions, ++collided;
      if (config.protocol == Protocol::kVlnce && r.actions >= config.max_actions) break;
    }
    rec.move_s = seconds(t);
    for (auto& cand : rec.candidates) cand.image = {};  // records and history keep numbers, not pictures
    history.push_back({rec.position, rec.yaw, c, agent.position(), false});
    r.steps.push_back(rec);
  }
  eval::VlnEpisodeInput in;
  in.path = r.path;
  for (const auto& p : r.path) {
    // A point the navmesh cannot route from (a goal on another island) falls back to the
    // straight-line distance, so NE stays a number.
    const double d = navmesh.geodesicDistance(p, episode.goal);
    in.distance_to_goal.push_back(std::isfinite(d) ? d : (episode.goal - p).norm());
  }
  in.reference = episode.gt_locations.empty() ? episode.reference_path : episode.gt_locations;
  in.start_distance = episode.geodesic_distance > 0 ? episode.geodesic_distance : in.distance_to_goal.front();
  in.success_radius = config.success_radius;
  in.stop_called = r.stop_called;
  in.forward_steps = forward_steps, in.collided_steps = collided;
  in.dtw = config.dtw;
  r.metrics = eval::vlnEpisodeMetrics(in, config.successRule());
  r.navigator = navigator.episodeStats();
  r.seconds = seconds(start);
  return r;
}

}  // namespace smartway::nav
