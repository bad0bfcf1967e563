#pragma once
// Layer runs: run orchestration: eval_vln, the robot step, the run's navigators. Never trains
// a network or writes datasets.
//
// What eval_vln runs: a set of episodes through the runner with one navigator per worker,
// scenes shared, and one predictor service (model/panorama_predictor.h) that runs the waypoint
// model on the panoramas of every worker in batches, with all intra-op threads; the workers
// render, navigate and move. The run folder:
//   episodes.jsonl  one line per finished episode, appended (and flushed) as it ends: id, scene,
//                   metrics, the full path, the actions, candidates per step, timings, the
//                   navigator's counters (LLM calls, tokens, cost_usd, re-asks, fallbacks,
//                   backtracks), or the error that stopped it (an LLM failure names its kind; a
//                   fatal one, such as a refused key, stops the run with exit code 2). A rerun (after kill -9 too) skips every episode with
//                   a result line, retries failed ones and drops a torn last line.
//   metrics.json    TL, NE (metres), OSR, SR, SPL, nDTW, SDTW, collisions (percent),
//                   collision_count, num_episodes, num_failed, protocol, navigator, candidates,
//                   camera_rig {training, evaluation, changed, resized}, navigator_stats, llm
//                   {model, base_url, prompt_tokens, completion_tokens, cost_usd}
//   traces/         mllm: per episode the prompts and replies of every step (mllm/mllm_navigator.h)
//   table.md        the same in the layout of SmartWay's Table I
//   vis/<id>.png    top-down maps of the first `vis_episodes` selected episodes (runs/top_down.h), and
//   vis/<id>/step<k>.jpg  their steps' RGB panoramas, views 0..11 left to right (`vis_panorama_px` high)
#include <filesystem>
#include <optional>
#include <string>

#include "core/result_settings.h"
#include "eval/vln_metrics.h"
#include "llm/client.h"
#include "model/precision.h"
#include "nav/episode.h"
#include "nav/navigator.h"
#include "nav/runner.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::runs {

struct VlnEvalConfig {
  std::filesystem::path episodes_file, gt_file, scenes_dir;
  sim::UpAxis up_axis = sim::UpAxis::Y;
  nav::EpisodeSubset subset;
  std::filesystem::path checkpoint;  ///< the waypoint predictor (predicted candidates)
  std::optional<model::PrecisionConfig> precision;  ///< `precision`: replaces the checkpoint's
  nav::RunnerConfig runner;
  nav::NavigatorConfig navigator;
  llm::ClientConfig llm;     ///< navigator.type mllm: the `llm` section
  int workers = 1;           ///< episodes in parallel, [1, 256]
  int batch_panoramas = 0;   ///< `vln.batch_panoramas`: the predictor service's batch (all
                             ///< workers' queued panoramas), 0 = what the queue holds, [0, 256]
  int vis_episodes = 20;     ///< top-down pictures of the first N episodes, [0, 100000]
  int vis_panorama_px = 96;  ///< their steps' panoramas, this many pixels high (0: none), [0, 1024]

  /// Reads `episodes: {file, gt_file, scenes_dir, up_axis, ids_file, limit}`, `vln: {...}`
  /// (RunnerConfig), `navigator: {...}`, `checkpoint`, `workers`, and `camera` / `agent`.
  static VlnEvalConfig fromConfig(const core::ConfigSection& root);
};

struct VlnEvalSummary {
  eval::VlnMetrics metrics;
  nav::NavigatorStats navigator;  ///< summed over the finished episodes
  int num_failed = 0, ran_now = 0, skipped = 0;
  int llm_failed = 0;       ///< of num_failed, those an LLM request failed (the rest: their input)
  std::string first_error;  ///< the first failed episode of the selection: its id and error
};

/// A run whose selected episodes all failed has no result to report (ours): InputError when each
/// failed on its input (scene, start), another error when an LLM request failed any; else nothing.
void throwIfNothingFinished(const VlnEvalSummary& summary);

/// What a resumed run folder's episodes must share (core/result_settings.h, ours): every
/// resolved setting except those that leave an episode's result alone, with the checkpoint's,
/// the episode files' and the prompts' content in place of their paths, and the content of the
/// navmesh file each scene of the episode file runs on ("navmesh of <scene>"; "no file": built,
/// nav::resolveSceneFiles), since a navmesh decides every geodesic and collision. eval_vln
/// refuses to resume episodes.jsonl under other settings.
core::ResultSettingsOptions vlnResultSettings(const VlnEvalConfig& config);

/// Runs (or resumes) the evaluation into `out_dir`; see above.
VlnEvalSummary runVlnEvaluation(const VlnEvalConfig& config, const std::filesystem::path& out_dir);

/// Threads of each scene's renderer for `workers` workers sharing `cores` (ours): the cores the
/// workers leave free while they render, at least one. One worker on two cores renders on both.
int renderThreadsPerWorker(int cores, int workers);

/// The rows as markdown: SmartWay's Table I layout (TL, NE, OSR, SR, SPL, nDTW, SDTW,
/// collisions), or for the robot protocol its Table IV layout (SR, NE).
std::string vlnTable(const std::vector<std::pair<std::string, eval::VlnMetrics>>& rows,
                     nav::Protocol protocol = nav::Protocol::kOpenNav);

}  // namespace smartway::runs
