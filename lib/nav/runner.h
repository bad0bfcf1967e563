#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// The episode runner. Per navigator step: render the panorama at the agent's pose with the
// configured rig; get the candidates (`predicted`: the waypoint model, once per pose; `graph`:
// the navigation graph's neighbours of the viewpoint the agent stands on, the upper bound that
// separates predictor errors from navigator errors; `uniform` / `free_space`: the untrained
// baselines of data/baselines.h on the same panorama); ask the navigator; execute the move with
// sim::Agent::moveTo (rotate, then 0.25 m forward sub-steps with sliding), recording every
// sub-step and collision; a backtrack walks the navmesh's shortest path back to the earlier
// viewpoint and then faces away from where the agent was; stop on STOP or when the budget is
// spent. What the runner renders and attaches (candidate images, object tags by the run's tagger,
// history) is what the navigator needs (Navigator::needs(), nav/navigator_registry.h). Then the
// VLN-CE metrics (eval/vln_metrics.h) with geodesic distances on the scene's navmesh.
//
// Protocols (`protocol`; the README's protocol table gives every rule and its upstream line).
// `trainer` = SmartWay-Code 97af4df vlnce_baselines/common/base_il_trainer.py; `measures` =
// jacobkrantz/VLN-CE d2f7373 habitat_extensions/measures.py:
//   smartway SmartWay-Code's eval loop: success = the last action is STOP and the final distance
//            <= 3.0 (trainer:547); NE and OSR (<=) on the distances its Position measure records,
//            the start and each move's end (trainer:546, :549; its habitat_extensions/
//            measures.py:47-58); STOP only from the third decision (trainer:470 `if step >=2`);
//            at most 20 env steps, one per move and one for STOP (MAX_EPISODE_STEPS of the
//            parent task configs, vlnce_task.yaml:2); nDTW by fastdtw over the dense path,
//            repeats kept (trainer:558-559); SPL's d0 the geodesic at reset (trainer:552)
//   vlnce    VLN-CE's measures on habitat-lab v0.1.7: success needs STOP and NE < 3.0 (habitat
//            nav.py Success); OSR < 3.0 at every position (measures:109-111); nDTW by fastdtw
//            with a position equal to the previous one dropped (measures:274-291); SPL's d0 the
//            geodesic at reset (habitat SPL); at most 500 low-level actions (15 deg turns and
//            0.25 m steps; VLN-CE 00cae26 vlnce_task.yaml:2)
//   opennav  ours, after the Open-Nav / ETPNav eval loops' `distances[-1] <= 3.`: success when
//            the final NE <= 3.0 without STOP, OSR (<) at every position, a budget of navigator
//            steps (default 6, ours), exact DTW
//   robot    SmartWay's real-world runs (paper Sec. V-D, Table IV) in simulation: the robot runs
//            the same navigator loop, so every rule of `smartway` above (STOP needed and from the
//            third decision, 20 env steps, NE / OSR at the move ends, fastdtw), with the paper's
//            real-world success radius of 2.0 m (docs/reference.md section 2). That the robot
//            kept the simulator's 20-step budget is ours: the paper gives 25 instructions and the
//            2 m radius, no budget. Pair it with configs/camera/turtlebot4_oakd_pro.yaml
#include <chrono>
#include <string>
#include <vector>

#include "core/camera_rig.h"
#include "eval/vln_metrics.h"
#include "nav/episode.h"
#include "nav/navigator.h"
#include "nav/scene_assets.h"
#include "sim/agent.h"

namespace smartway::core {
class ConfigSection;
class CpuBudget;
}  // namespace smartway::core
namespace smartway::model {
class PanoramaPredictor;
struct PredictionTiming;
}  // namespace smartway::model

namespace smartway::nav {

/// Priorities of a step's compute in RunnerConfig::cpu_budget (ours, issue 24): the work that
/// brings a worker to its navigator call goes first (candidate images, then the predictor's
/// batch, then a new step's panorama). Workers then leave for the LLM one or two at a time and
/// their waits overlap the other workers' compute; batches stay small. Panoramas first instead
/// gathered every worker into one big batch, released them together into the LLM wait (a convoy:
/// the cores idle while all wait) and ran DINOv2 on up to 96 views at once, which costs twice the
/// CPU per view here (bench_nav: 43 % and 44 % of the bound at 8 workers, against 99 %).
constexpr int kPanoramaPriority = 0;
constexpr int kWaypointsPriority = 1;
constexpr int kCandidateImagesPriority = 2;

// The protocols (banner above) are eval's (eval/vln_metrics.h): metrics.json records one, and
// the report reads it back through the same name table.
using eval::kProtocolNames;
using eval::Protocol;
using eval::protocolName;
/// Where the candidates come from: the trained predictor, the navigation graph (upper bound), or
/// one of the untrained baselines of data/baselines.h (what training must beat).
enum class CandidateSource { kPredicted, kGraph, kUniform, kFreeSpace };
inline constexpr core::EnumName<CandidateSource> kCandidateSourceNames[] = {
    {CandidateSource::kPredicted, "predicted"},
    {CandidateSource::kGraph, "graph"},
    {CandidateSource::kUniform, "uniform"},
    {CandidateSource::kFreeSpace, "free_space"},
};
inline const char* candidateSourceName(CandidateSource source) {
  return core::enumName(kCandidateSourceNames, source);
}

struct RunnerConfig {
  Protocol protocol = Protocol::kOpenNav;
  double success_radius = 3.0;  ///< metres, > 0 (robot: 2.0 unless set)
  int max_navigator_steps =
      6;                  ///< opennav / robot / smartway budget (smartway, robot: 20), [1, 1000]
  int max_actions = 500;  ///< vlnce budget of low-level actions, [1, 100000]
  CandidateSource candidates = CandidateSource::kPredicted;
  double graph_snap_m = 1.0;  ///< graph candidates: the agent stands on a node within this
  core::CameraRigConfig rig;
  sim::AgentConfig agent;
  eval::DtwMethod dtw =
      eval::DtwMethod::kExact;  ///< `dtw: exact | fastdtw | fastdtw_py` (smartway, vlnce: fastdtw)
  int stop_from_step = 0;       ///< the first decision that may STOP (smartway, robot: 2)
  int keep_panorama_px = 0;     ///< > 0: keep each step's RGB views side by side, this many pixels
      ///< high (the report's episode viewer; eval_vln sets it for vis episodes)

  /// Reads `protocol`, `success_radius`, `max_navigator_steps`, `max_actions`, `candidates` and
  /// the `camera` and `agent` sections of `root`.
  static RunnerConfig fromConfig(const core::ConfigSection& section,
                                 const core::ConfigSection& root);
  /// The protocol's metric rules with this config's DTW.
  eval::MetricRules metricRules() const;
  /// The run's cores, shared with other workers and the predictor service: each render holds
  /// the renderer's threads while it runs (kPanoramaPriority, kCandidateImagesPriority). Not
  /// owned; outlives the run. Null: renders take the cores they find.
  core::CpuBudget* cpu_budget = nullptr;
  /// The run's one tagger: tags the candidates of navigators that need tags (required then).
  /// Not owned; outlives the run.
  const Tagger* tagger = nullptr;
};

struct StepRecord {
  core::Vec3 position;  ///< where the step began
  double yaw = 0;
  std::vector<Candidate> candidates;
  Decision decision;
  core::Vec3 backtrack_target;  ///< kBacktrack: the viewpoint returned to
  core::ImageU8 panorama;  ///< keep_panorama_px > 0: views 0..11 left to right (view 0 = ahead)
  int sub_steps = 0, collisions = 0;
  /// Seconds: the panorama's render; the predictor's queue wait and this panorama's share of its
  /// batch's encoders and head (model/panorama_predictor.h); the candidates' own images, their
  /// tags, the navigator's decision and the move.
  double render_s = 0, wait_s = 0, encode_s = 0, predict_s = 0, images_s = 0, tag_s = 0,
         navigate_s = 0, move_s = 0;
};

struct EpisodeResult {
  std::string episode_id, scene_id;
  eval::VlnEpisodeMetrics metrics;
  std::vector<core::Vec3> path;       ///< start, then every sub-step position
  std::vector<bool> path_collided;    ///< per path position: the sub-step that reached it collided
  std::vector<double> path_distance;  ///< geodesic distance to the goal of every path position
  std::vector<int>
      move_ends;  ///< path index where each move ended (the protocol's measured points)
  std::vector<StepRecord> steps;
  bool stop_called = false;
  int actions = 0;           ///< low-level actions taken (turns of 15 deg + sub-steps)
  NavigatorStats navigator;  ///< the navigator's counters (LLM calls, tokens, cost, ...)
  double seconds = 0;
};

/// The candidates of a panorama's views at pose (at, yaw): predicted (needs `predictor`), uniform
/// or free_space (graph candidates need the scene: runEpisode). `timing`: the predictor's.
std::vector<Candidate> panoramaCandidates(CandidateSource source,
                                          const model::PanoramaPredictor* predictor,
                                          const std::vector<core::ImageU8>& rgb,
                                          const std::vector<core::ImageF32>& depth,
                                          const RunnerConfig& config, const core::Vec3& at,
                                          double yaw, model::PredictionTiming* timing = nullptr);

/// Runs one episode. `predictor` is needed for predicted candidates (shared by every worker).
/// InputError for a start off the navmesh or graph candidates on a scene without a graph.
EpisodeResult runEpisode(const Episode& episode, const SceneAssets& scene,
                         const model::PanoramaPredictor* predictor, Navigator& navigator,
                         const RunnerConfig& config);

}  // namespace smartway::nav
