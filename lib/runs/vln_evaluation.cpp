#include "runs/vln_evaluation.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "core/atomic_file.h"
#include "core/cpu_budget.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "core/jsonl.h"
#include "core/progress.h"
#include "core/image.h"
#include "eval/metrics_json.h"
#include "eval/records.h"
#include "llm/client.h"
#include "model/checkpoint.h"
#include "model/panorama_predictor.h"
#include "nav/scene_assets.h"
#include "runs/navigators.h"
#include "runs/top_down.h"

namespace smartway::runs {
namespace fs = std::filesystem;
using nav::CandidateSource;
using nav::candidateSourceName;
using nav::Decision;
using nav::decisionName;
using nav::Episode;
using nav::episodeFileName;
using nav::EpisodeResult;
using nav::kWaypointsPriority;
using nav::loadEpisodes;
using nav::Navigator;
using nav::NavigatorConfig;
using nav::NavigatorStats;
using nav::navigatorTypeName;
using nav::parseShard;
using nav::promptStyleName;
using nav::Protocol;
using nav::protocolName;
using nav::runEpisode;
using nav::RunnerConfig;
using nav::SceneAssets;
using nav::SceneCache;
using nav::SceneCacheOptions;
using nav::selectEpisodes;

VlnEvalConfig VlnEvalConfig::fromConfig(const core::ConfigSection& root) {
  VlnEvalConfig c;
  const auto e = root.section("episodes");
  c.episodes_file = e.requireString("file");
  c.gt_file = e.getString("gt_file", "");
  c.scenes_dir = e.requireString("scenes_dir");
  c.up_axis = e.getEnum("up_axis", sim::UpAxis::Y, sim::kUpAxisNames);
  c.subset.ids_file = e.getString("ids_file", "");
  c.subset.limit = e.getInt("limit", 0, core::Bounds::atLeast(0));
  if (const auto shard = e.getString("shard", ""); !shard.empty())
    c.subset = parseShard(shard, c.subset);  // "i/n"
  c.checkpoint = root.getString("checkpoint", "");
  c.precision = model::precisionOverride(root);
  c.runner = RunnerConfig::fromConfig(root.section("vln"), root);
  c.batch_panoramas =
      root.section("vln").getInt("batch_panoramas", 0, core::Bounds::between(0, 256));
  c.navigator = NavigatorConfig::fromConfig(root.section("navigator"));
  if (navigators().needs(c.navigator).llm)
    c.llm = llm::ClientConfig::fromConfig(root.section("llm"));
  c.workers = root.getInt("workers", 1, core::Bounds::between(1, 256));
  c.vis_episodes = root.getInt("vis_episodes", c.vis_episodes, core::Bounds::between(0, 100000));
  c.vis_panorama_px =
      root.getInt("vis_panorama_px", c.vis_panorama_px, core::Bounds::between(0, 1024));
  model::rejectRetiredRigFlag(root);
  if (c.runner.candidates == CandidateSource::kPredicted && c.checkpoint.empty())
    root.fail(
        "checkpoint",
        "predicted candidates need a train_waypoint checkpoint (or set vln.candidates: graph)");
  return c;
}

core::ResultSettingsOptions vlnResultSettings(const VlnEvalConfig& c) {
  core::ResultSettingsOptions o;
  o.results_file = "episodes.jsonl";
  o.free_keys = {
      "threads", "workers", "vln.batch_panoramas",  // results equal --workers 1 (README)
      "episodes.limit", "episodes.shard", "episodes.ids_file",  // which episodes, not how
      "episodes.scenes_dir",  // the scenes are the ones the episodes (whose content counts) name
      "vis_episodes", "vis_panorama_px", "navigator.trace_images",  // pictures and traces only
      "precision.allow_emulated",                                   // a speed, not a result
      // How the LLM is reached and its replies cached, not what it is asked or answers.
      "llm.api_key_env", "llm.max_concurrency", "llm.connect_timeout_s", "llm.timeout_s",
      "llm.max_retries", "llm.retry_base_s", "llm.retry_max_s", "llm.cache", "llm.cache_file"};
  o.content_keys = {"checkpoint", "episodes.file", "episodes.gt_file", "navigator.prompts"};
  // Every scene of the file, not of the selection, so a larger --limit still resumes. The scene
  // ids are the episode file's: the gt file (11 MB for R2R-CE val_unseen) is read by the run.
  for (const auto& [scene, file] :
       nav::resolveSceneFiles(loadEpisodes(c.episodes_file), c.scenes_dir).navmesh)
    o.content_files["navmesh of " + scene] = file;
  return o;
}

namespace {

// Which rule set produced metrics.json, spelled out so a reader needs no source.
nlohmann::json metricRulesJson(const RunnerConfig& runner) {
  const auto rules = runner.metricRules();
  return {{"rule_set", protocolName(runner.protocol)},
          {"success_needs_stop", rules.success_needs_stop},
          {"radius_inclusive", rules.inclusive},
          {"distances_at", rules.endpoints_only ? "start_and_move_ends" : "every_position"},
          {"dtw", eval::dtwMethodName(rules.dtw)},
          {"dtw_drop_repeats", rules.dtw_drop_repeats},
          {"stop_from_step", runner.stop_from_step},
          {"budget", runner.protocol == Protocol::kVlnce
                         ? std::to_string(runner.max_actions) + " actions"
                         : std::to_string(runner.max_navigator_steps) + " navigator steps"}};
}

// An episode's line of episodes.jsonl (eval/records.h).
eval::EpisodeRecord episodeRecord(const EpisodeResult& r, const std::string& instruction) {
  eval::EpisodeRecord record;
  record.episode_id = r.episode_id;
  record.scene_id = r.scene_id;
  record.instruction = instruction;
  record.metrics = r.metrics;
  record.stop_called = r.stop_called;
  record.actions = r.actions;
  record.path = r.path;
  record.path_distance = r.path_distance;
  record.move_ends = r.move_ends;
  record.navigator = r.navigator;
  record.seconds = r.seconds;
  for (const auto& s : r.steps) {
    eval::EpisodeStep step;
    step.position = s.position;
    step.yaw = s.yaw;
    for (const auto& c : s.candidates)
      step.candidates.push_back({core::radToDeg(c.bearing_rad), c.distance_m, c.score, c.tags});
    step.action = decisionName(s.decision.kind);
    step.candidate = s.decision.candidate;
    step.sub_steps = s.sub_steps;
    step.collisions = s.collisions;
    step.seconds = {s.render_s, s.wait_s, s.encode_s,   s.predict_s,
                    s.images_s, s.tag_s,  s.navigate_s, s.move_s};
    if (s.decision.kind == Decision::Kind::kBacktrack ||
        s.decision.kind == Decision::Kind::kReverse)
      step.backtrack_to = eval::EpisodeStep::Backtrack{s.decision.backtrack_to, s.backtrack_target};
    record.steps.push_back(std::move(step));
  }
  return record;
}

eval::EpisodeRecord failedRecord(const Episode& e, const std::string& error,
                                 std::optional<std::string> error_kind = std::nullopt) {
  eval::EpisodeRecord record;
  record.episode_id = e.id;
  record.scene_id = e.scene_id;
  record.error = error;
  record.error_kind = std::move(error_kind);
  return record;
}

// The records of episodes.jsonl (the last line per id wins), typed as they are read, so a
// wrong-typed field names its line; a torn last line (a kill during the append) is cut so the
// next append starts clean. A record of a version before steps_taken gets it counted from its
// actions and steps by the run's protocol, as the runner counts it.
std::map<std::string, eval::EpisodeRecord> readDone(const fs::path& file, Protocol protocol) {
  std::map<std::string, eval::EpisodeRecord> done;
  core::readJsonl(
      file, "an episode record",
      [&](const nlohmann::json& j, int) {
        auto record = j.get<eval::EpisodeRecord>();
        if (!record.failed() && record.metrics.steps_taken == eval::kStepsTakenUnrecorded) {
          const auto moves = std::count_if(record.steps.begin(), record.steps.end(),
                                           [](const eval::EpisodeStep& s) {
                                             return s.action != decisionName(Decision::Kind::kStop);
                                           });
          record.metrics.steps_taken = eval::stepsTaken(
              protocol, record.actions, static_cast<int>(moves), record.stop_called);
        }
        done[record.episode_id] = std::move(record);
      },
      core::TornTail::kTruncate);
  return done;
}
}  // namespace

std::string vlnTable(const std::vector<std::pair<std::string, eval::VlnMetrics>>& rows,
                     Protocol protocol) {
  if (protocol == Protocol::kRobot) {
    std::string t = "| method | SR | NE | episodes |\n| --- | --- | --- | --- |\n";
    for (const auto& [name, m] : rows) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "| %s | %.1f | %.2f | %lld |\n", name.c_str(), m.sr, m.ne,
                    static_cast<long long>(m.num_episodes));
      t += buf;
    }
    return t;
  }
  std::string t =
      "| method | TL | NE | OSR | SR | SPL | nDTW | SDTW | collisions | episodes |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [name, m] : rows) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "| %s | %.2f | %.2f | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %lld |\n",
                  name.c_str(), m.tl, m.ne, m.osr, m.sr, m.spl, m.ndtw, m.sdtw, m.collisions,
                  static_cast<long long>(m.num_episodes));
    t += buf;
  }
  return t;
}

namespace {
// The waypoint model and the one service that runs it for every worker (predicted candidates;
// empty otherwise). `service` is declared after `model`: it joins before the model goes.
struct PredictorService {
  std::unique_ptr<model::WaypointModel> model;
  std::unique_ptr<model::PanoramaPredictor> service;
  model::RigAdaptation adapted;
};

PredictorService startPredictor(const VlnEvalConfig& c, core::CpuBudget& cpu) {
  PredictorService p;
  if (c.runner.candidates != CandidateSource::kPredicted) return p;
  auto deployed = model::loadModelForRig(c.checkpoint, c.precision, c.runner.rig);
  p.model = std::move(deployed.model);
  p.adapted = deployed.adapted;
  if (const auto what = p.adapted.describe(c.runner.rig); !what.empty())
    spdlog::warn("eval_vln: {}", what);
  model::PanoramaPredictorOptions po;
  po.max_batch = c.batch_panoramas;
  po.cpu_budget = &cpu;
  po.budget_priority = kWaypointsPriority;
  p.service = std::make_unique<model::PanoramaPredictor>(*p.model, po);
  return p;
}

// What the run's navigators share (runs/navigators.h), logged once.
RunNavigators runNavigators(const VlnEvalConfig& c, const fs::path& out_dir) {
  RunNavigators run = setUpNavigators(c.navigator, c.llm, out_dir / "traces");
  spdlog::info("eval_vln: navigator {} ({})", navigatorTypeName(c.navigator.type),
               navigators().at(c.navigator.type).summary);
  if (run.needs.llm)
    spdlog::info("eval_vln: LLM {} at {} (cache: {})", c.llm.model, c.llm.base_url,
                 core::enumName(llm::kCacheModeNames, c.llm.cache));
  return run;
}

// The top-down map and the kept panoramas of a vis episode.
void writeEpisodeVisuals(const fs::path& out_dir, const SceneAssets& scene, const Episode& e,
                         const EpisodeResult& result, double success_radius) {
  const std::string name = episodeFileName(e.id);
  core::writePng(out_dir / "vis" / (name + ".png"), topDownMap(scene, e, result, success_radius));
  for (size_t k = 0; k < result.steps.size(); ++k)
    if (!result.steps[k].panorama.empty()) {
      const auto jpg = core::encodeRgb(result.steps[k].panorama, ".jpg", 80);
      core::writeFileAtomic(out_dir / "vis" / name / ("step" + std::to_string(k) + ".jpg"),
                            std::string(jpg.begin(), jpg.end()));
    }
}

// Which navmesh each scene of the selection ran on: the file's path, or "built" (from the mesh
// with sim::NavMeshConfig's defaults).
nlohmann::json navMeshesJson(const std::map<std::string, fs::path>& navmesh_files) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [scene, file] : navmesh_files) j[scene] = sim::navMeshOrigin(file);
  return j;
}

// Checked and said before the first episode, not when a scene first loads hours in (ours): a
// wrong scenes_dir or a corrupt navmesh file is refused before anything runs; scenes not there
// yet (a partial MP3D download) are named with the episodes they will fail; an MP3D run whose
// scans lack habitat's .navmesh measures on another navmesh than the published numbers did.
void checkSceneFiles(const nav::SceneFiles& files, const std::vector<Episode>& episodes,
                     const fs::path& scenes_dir) {
  const size_t scenes = files.navmesh.size() + files.missing.size();
  if (files.navmesh.empty() && !files.missing.empty())
    throw core::InputError(
        "none of the " + std::to_string(scenes) +
        " scene(s) of the selected episodes has a mesh under episodes.scenes_dir " +
        scenes_dir.string() + " (" + files.missing.begin()->second + ")");
  const auto listed = [](const std::vector<std::string>& names) {
    std::string text;
    for (size_t i = 0; i < names.size() && i < 10; ++i) text += (i ? ", " : "") + names[i];
    return names.size() > 10 ? text + ", ..." : text;
  };
  if (!files.missing.empty()) {
    std::vector<std::string> names;
    for (const auto& [scene, why] : files.missing) names.push_back(scene);
    const auto failing = std::count_if(episodes.begin(), episodes.end(), [&](const Episode& e) {
      return files.missing.count(e.scene_id) > 0;
    });
    spdlog::warn(
        "eval_vln: {} of {} scenes have no mesh under {}, so their {} episode(s) will fail (a "
        "rerun retries them): {}",
        names.size(), scenes, scenes_dir.string(), failing, listed(names));
  }
  std::vector<std::string> built;
  for (const auto& [scene, file] : files.navmesh) {
    if (!fs::exists(file)) built.push_back(scene);
    sim::checkNavMeshFile(file, scene);
  }
  if (built.empty()) {
    spdlog::info("eval_vln: {} scene(s), each on the navmesh file beside its mesh",
                 files.navmesh.size());
    return;
  }
  spdlog::warn(
      "eval_vln: {} of {} scenes have no navmesh file beside their mesh and run on one built "
      "from it, not on habitat's: {}",
      built.size(), files.navmesh.size(), listed(built));
}

// metrics.json: the VLN-CE keys (eval/metrics_json.h) and what produced them.
nlohmann::json runMetricsJson(const VlnEvalConfig& c,
                              const std::map<std::string, fs::path>& navmesh_files,
                              const VlnEvalSummary& summary, const PredictorService& p) {
  const auto* model = p.model.get();
  const NavigatorStats& stats = summary.navigator;
  nlohmann::json metrics = summary.metrics;
  metrics.update(
      {{"num_failed", summary.num_failed},
       {"protocol", protocolName(c.runner.protocol)},
       {"success_radius", c.runner.success_radius},
       {"navigator", navigatorTypeName(c.navigator.type)},
       {"dtw", eval::dtwMethodName(c.runner.dtw)},
       {"metric_rules", metricRulesJson(c.runner)},
       {"navigator_style", promptStyleName(c.navigator.style)},
       {"precision",
        model ? nlohmann::json{{"rgb", model::precisionName(model->config().precision.rgb)},
                               {"depth", model::precisionName(model->config().precision.depth)},
                               {"head", model::precisionName(model->config().precision.head)},
                               {"why", model->config().precision.reason}}
              : nlohmann::json(nullptr)},
       {"candidates", candidateSourceName(c.runner.candidates)},
       {"navmesh", navMeshesJson(navmesh_files)},
       {"camera_rig",
        nlohmann::json::parse(p.adapted.toJson(
            c.runner.rig, model ? model->config().input_adapter : model::InputAdapter::kResize))},
       {"navigator_stats", stats},
       {"llm", navigators().needs(c.navigator).llm
                   ? nlohmann::json{{"model", c.llm.model},
                                    {"base_url", c.llm.base_url},
                                    {"prompt_tokens", stats.prompt_tokens},
                                    {"completion_tokens", stats.completion_tokens},
                                    {"cost_usd", stats.cost_usd}}
                   : nlohmann::json()}});
  return metrics;
}

// The work list: every selected episode without a finished record (failed ones run again), in
// the order habitat runs them: grouped by scene, the scenes in the order their first episode has
// in the selection, file order within a scene (habitat-lab habitat/core/dataset.py
// EpisodeIterator._group_scenes, `scene_sort_keys[e.scene_id] = len(scene_sort_keys)`, on by
// default; SmartWay-Code 97af4df base_il_trainer.py:271 sets ITERATOR_OPTIONS.SHUFFLE = False). The
// first appearance counts over the whole selection, so a resumed run keeps the order. Not
// reproduced (ours): SmartWay-Code's VLNCEDatasetV1.from_json shuffles the file's episodes first
// (habitat_extensions/task.py:132, after `random.seed(0)` at import, task.py:17), a permutation
// that depends on the Python process's random state at load time; every metric is a mean over the
// whole selection, so no number depends on the order (SmartWay-Code's eval.sh evaluates
// `EVAL.SPLIT rand100`, 100 episodes, every one of which its loop scores). Each scene is loaded
// once and released when its last episode ends.
std::vector<const Episode*> episodesToRun(const std::vector<Episode>& episodes,
                                          const std::map<std::string, eval::EpisodeRecord>& done,
                                          VlnEvalSummary& summary) {
  std::map<std::string, size_t> scene_rank;  // scene -> its rank by first appearance
  for (const auto& e : episodes) scene_rank.emplace(e.scene_id, scene_rank.size());
  std::vector<const Episode*> todo;
  for (const auto& e : episodes) {
    auto it = done.find(e.id);
    if (it != done.end() && !it->second.failed())
      ++summary.skipped;
    else
      todo.push_back(&e);
  }
  std::stable_sort(todo.begin(), todo.end(), [&](const Episode* a, const Episode* b) {
    return scene_rank.at(a->scene_id) < scene_rank.at(b->scene_id);
  });
  return todo;
}

// Metrics over the selected episodes, in episode order (independent of worker timing).
void summarize(const std::vector<Episode>& episodes,
               const std::map<std::string, eval::EpisodeRecord>& done, VlnEvalSummary& summary) {
  eval::VlnMetricsAccumulator acc;
  for (const auto& e : episodes) {
    const auto it = done.find(e.id);
    if (it == done.end()) continue;
    if (it->second.failed()) {
      if (!summary.num_failed++) summary.first_error = "episode " + e.id + ": " + *it->second.error;
      summary.llm_failed += it->second.error_kind.has_value();
      continue;
    }
    acc.add(it->second.metrics);
    summary.navigator += it->second.navigator;
  }
  summary.metrics = acc.result();
}

// The workers' shared state: the queue of episodes and the first fatal error.
struct EpisodeQueue {
  std::vector<const Episode*> todo;
  std::atomic<size_t> next{0};
  std::mutex mutex;  // guards fatal, unfinished, and the run's records and ran_now
  std::exception_ptr fatal;
  std::map<std::string, int> unfinished;  // scene id -> its episodes of `todo` not yet ended

  explicit EpisodeQueue(std::vector<const Episode*> episodes) : todo(std::move(episodes)) {
    for (const Episode* e : todo) ++unfinished[e->scene_id];
  }

  // Counts `e` as ended; true when it was its scene's last, so the scene can go (ours: held to
  // the end of the run, every MP3D scan of val_unseen stayed in memory at once).
  bool endedLastOfScene(const Episode& e) {
    std::lock_guard<std::mutex> lock(mutex);
    return --unfinished[e.scene_id] == 0;
  }

  // Stops every worker after its current episode, keeping the first error.
  void fail(std::exception_ptr error) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!fatal) fatal = std::move(error);
    next = todo.size();
  }
};

// Loads the next scene of the work list while the workers run the current one (ours): with the
// work grouped by scene, two workers on 20 textured houses otherwise waited on each load in turn
// (13.8 s against 9.9 s in file order, which had loaded two scenes at once).
class ScenePrefetch {
 public:
  explicit ScenePrefetch(SceneCache& scenes) : scenes_(scenes) {}
  ScenePrefetch(const ScenePrefetch&) = delete;
  ScenePrefetch& operator=(const ScenePrefetch&) = delete;
  ~ScenePrefetch() {
    for (auto& t : threads_) t.join();
  }

  // Called as a worker takes todo[i]: when it is the first episode of its scene, starts loading
  // the scene that follows it.
  void onTaken(const std::vector<const Episode*>& todo, size_t i) {
    if (i > 0 && todo[i - 1]->scene_id == todo[i]->scene_id) return;
    size_t next = i + 1;
    while (next < todo.size() && todo[next]->scene_id == todo[i]->scene_id) ++next;
    if (next == todo.size()) return;
    const std::string scene = todo[next]->scene_id;
    std::lock_guard<std::mutex> lock(mutex_);
    threads_.emplace_back([this, scene] {
      try {
        scenes_.get(scene);
      } catch (const std::exception&) {  // its episodes load it again and record why it failed
      }
    });
  }

 private:
  SceneCache& scenes_;
  std::mutex mutex_;
  std::vector<std::thread> threads_;
};

// One episode's record: its result, or the error that failed only this episode. Errors that would
// fail every episode (a fatal LLM error, a bug) stop the run through `queue.fail` (nullopt).
std::optional<eval::EpisodeRecord> runOne(const Episode& e, bool vis, const VlnEvalConfig& c,
                                          const RunnerConfig& runner, SceneCache& scenes,
                                          const model::PanoramaPredictor* predictor,
                                          Navigator& navigator, const fs::path& out_dir,
                                          core::JsonlAppender& appender, EpisodeQueue& queue) {
  try {
    const auto scene = scenes.get(e.scene_id);
    RunnerConfig episode_runner = runner;
    if (vis) episode_runner.keep_panorama_px = c.vis_panorama_px;
    const auto result = runEpisode(e, *scene, predictor, navigator, episode_runner);
    auto record = episodeRecord(result, e.instruction);
    if (vis) writeEpisodeVisuals(out_dir, *scene, e, result, c.runner.success_radius);
    return record;
  } catch (const core::InputError& err) {  // this episode's input: record it, run the rest
    spdlog::error("episode {}: {}", e.id, err.what());
    return failedRecord(e, err.what());
  } catch (const llm::LlmError& err) {
    // A request that failed (retries spent, too large, refused) fails this episode; a rerun
    // retries it. A fatal one (key, quota, URL, cache miss) would fail every episode: stop.
    spdlog::error("episode {}: LLM: {}", e.id, err.what());
    const auto record =
        failedRecord(e, std::string("LLM: ") + err.what(), llm::failureKindName(err.kind()));
    if (err.kind() != llm::FailureKind::kFatal) return record;
    appender.append(record);
    queue.fail(std::make_exception_ptr(core::InputError(std::string("LLM: ") + err.what())));
    return std::nullopt;
  } catch (...) {
    queue.fail(std::current_exception());
    return std::nullopt;
  }
}
}  // namespace

void throwIfNothingFinished(const VlnEvalSummary& summary) {
  if (summary.num_failed == 0 || summary.metrics.num_episodes > 0) return;
  const std::string what =
      "every one of the " + std::to_string(summary.num_failed) +
      " selected episodes failed, so the metrics cover none (the first: " + summary.first_error +
      "); episodes.jsonl has each error, and a rerun "
      "retries them";
  if (summary.llm_failed == 0) throw core::InputError(what);
  throw std::runtime_error(what);
}

int renderThreadsPerWorker(int cores, int workers) {
  // One render thread per worker left a one-worker run's second core idle through its renders
  // (bench_nav depth-only on two cores: 36.7 ms of render a step that way, 17.8 on both; README).
  // A render holds its threads in the CPU budget, so a wider render never overlaps a batch.
  return std::max(1, cores / std::max(1, workers));
}

VlnEvalSummary runVlnEvaluation(const VlnEvalConfig& c, const fs::path& out_dir) {
  const auto all = loadEpisodes(c.episodes_file, c.gt_file);
  const auto episodes = selectEpisodes(all, c.subset);
  const auto scene_files = nav::resolveSceneFiles(episodes, c.scenes_dir);
  checkSceneFiles(scene_files, episodes, c.scenes_dir);
  // The run's cores, taken in turns by the workers' renders and the predictor's batches (ours:
  // issue 24, eight workers' renders preempting the service's threads doubled a step's CPU).
  core::CpuBudget cpu(model::intraOpThreads());
  const PredictorService predictor = startPredictor(c, cpu);
  RunnerConfig runner = c.runner;
  runner.cpu_budget = &cpu;
  fs::create_directories(out_dir);
  const fs::path jsonl = out_dir / "episodes.jsonl";
  auto done = readDone(jsonl, c.runner.protocol);
  VlnEvalSummary summary;
  EpisodeQueue queue(episodesToRun(episodes, done, summary));
  if (summary.skipped)
    spdlog::info("eval_vln: resuming, {} of {} episodes already done", summary.skipped,
                 episodes.size());
  spdlog::info("eval_vln: {} episodes, protocol {}, navigator {}, {} candidates, {} worker(s)",
               queue.todo.size(), protocolName(c.runner.protocol),
               navigatorTypeName(c.navigator.type), candidateSourceName(c.runner.candidates),
               c.workers);
  const RunNavigators run_navigators = runNavigators(c, out_dir);
  runner.tagger = run_navigators.tagger.get();
  SceneCacheOptions so;
  so.scenes_dir = c.scenes_dir;
  so.up_axis = c.up_axis;
  so.render_threads = renderThreadsPerWorker(cpu.cores(), c.workers);  // taken from `cpu`
  SceneCache scenes(so);
  core::JsonlAppender appender(jsonl);
  core::Progress progress("eval_vln", static_cast<int64_t>(queue.todo.size()), "episode", 5.0);
  ScenePrefetch prefetch(scenes);
  auto worker = [&] {
    auto navigator = run_navigators.make();
    for (size_t i = queue.next++; i < queue.todo.size(); i = queue.next++) {
      const Episode& e = *queue.todo[i];
      prefetch.onTaken(queue.todo, i);
      // The first vis_episodes of the selection, so a resumed run draws what a straight one does.
      const bool vis = &e - episodes.data() < c.vis_episodes;
      const auto record = runOne(e, vis, c, runner, scenes, predictor.service.get(), *navigator,
                                 out_dir, appender, queue);
      if (queue.endedLastOfScene(e)) scenes.release(e.scene_id);
      if (!record) return;
      appender.append(*record);
      {
        std::lock_guard<std::mutex> lock(queue.mutex);
        done[e.id] = *record;
        ++summary.ran_now;
      }
      progress.advance();
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < c.workers; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (queue.fatal) std::rethrow_exception(queue.fatal);
  summarize(episodes, done, summary);
  core::writeJsonAtomic(out_dir / "metrics.json",
                        runMetricsJson(c, scene_files.navmesh, summary, predictor));
  std::string table =
      vlnTable({{navigatorTypeName(c.navigator.type), summary.metrics}}, c.runner.protocol);
  if (summary.num_failed)  // the metrics are over fewer episodes than the selection
    table += "\n" + eval::failedEpisodesText(summary.num_failed, summary.metrics.num_episodes) +
             " (their errors are in episodes.jsonl).\n";
  core::writeFileAtomic(out_dir / "table.md", table);
  return summary;
}

}  // namespace smartway::runs
