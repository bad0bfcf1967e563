#include "nav/vln_evaluation.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/fault.h"
#include "core/json_io.h"
#include "core/progress.h"
#include "core/image.h"
#include "llm/client.h"
#include "model/checkpoint.h"
#include "model/panorama_predictor.h"
#include "nav/top_down.h"

namespace smartway::nav {
namespace fs = std::filesystem;

VlnEvalConfig VlnEvalConfig::fromConfig(const core::ConfigSection& root) {
  VlnEvalConfig c;
  const auto e = root.section("episodes");
  c.episodes_file = e.requireString("file");
  c.gt_file = e.getString("gt_file", "");
  c.scenes_dir = e.requireString("scenes_dir");
  c.up_axis = sim::parseUpAxis(e.getChoice("up_axis", "y", {"y", "z"}));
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
  if (c.navigator.type == "mllm") c.llm = llm::ClientConfig::fromConfig(root.section("llm"));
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

namespace {

nlohmann::json episodeMetricsJson(const eval::VlnEpisodeMetrics& m) {
  return {{"TL", m.tl},
          {"NE", m.ne},
          {"oracle_success", m.oracle_success},
          {"success", m.success},
          {"SPL", m.spl},
          {"nDTW", m.ndtw},
          {"SDTW", m.sdtw},
          {"collision_rate", m.collision_rate},
          {"collisions", m.collisions}};
}

eval::VlnEpisodeMetrics episodeMetricsFromJson(const nlohmann::json& j) {
  eval::VlnEpisodeMetrics m;
  m.tl = j.at("TL"), m.ne = j.at("NE"), m.oracle_success = j.at("oracle_success"),
  m.success = j.at("success");
  m.spl = j.at("SPL"), m.ndtw = j.at("nDTW"), m.sdtw = j.at("SDTW"),
  m.collision_rate = j.at("collision_rate");
  m.collisions = j.at("collisions");
  return m;
}

nlohmann::json statsJson(const NavigatorStats& s) {
  return {{"llm_calls", s.llm_calls},
          {"cache_hits", s.cache_hits},
          {"reasks", s.reasks},
          {"fallbacks", s.fallbacks},
          {"backtracks", s.backtracks},
          {"prompt_tokens", s.prompt_tokens},
          {"completion_tokens", s.completion_tokens},
          {"cost_usd", s.cost_usd},
          {"llm_seconds", s.llm_seconds}};
}

NavigatorStats statsFromJson(const nlohmann::json& j) {
  NavigatorStats s;
  if (!j.is_object()) return s;  // records of runs before navigator stats
  s.llm_calls = j.value("llm_calls", 0), s.cache_hits = j.value("cache_hits", 0),
  s.reasks = j.value("reasks", 0);
  s.fallbacks = j.value("fallbacks", 0), s.backtracks = j.value("backtracks", 0);
  s.prompt_tokens = j.value("prompt_tokens", 0),
  s.completion_tokens = j.value("completion_tokens", 0);
  s.cost_usd = j.value("cost_usd", 0.0), s.llm_seconds = j.value("llm_seconds", 0.0);
  return s;
}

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

nlohmann::json resultJson(const EpisodeResult& r) {
  nlohmann::json path = nlohmann::json::array(), steps = nlohmann::json::array();
  for (const auto& p : r.path) path.push_back(core::vec3Json(p));
  for (const auto& s : r.steps) {
    nlohmann::json cands = nlohmann::json::array();
    for (const auto& c : s.candidates)
      cands.push_back({{"bearing_deg", core::radToDeg(c.bearing_rad)},
                       {"distance_m", c.distance_m},
                       {"score", c.score},
                       {"tags", c.tags}});
    steps.push_back({{"position", core::vec3Json(s.position)},
                     {"yaw", s.yaw},
                     {"candidates", cands},
                     {"action", decisionName(s.decision.kind)},
                     {"candidate", s.decision.candidate},
                     {"sub_steps", s.sub_steps},
                     {"collisions", s.collisions},
                     {"seconds",
                      {{"render", s.render_s},
                       {"wait", s.wait_s},
                       {"encode", s.encode_s},
                       {"predict", s.predict_s},
                       {"images", s.images_s},
                       {"tag", s.tag_s},
                       {"navigate", s.navigate_s},
                       {"move", s.move_s}}}});
  }
  nlohmann::json j{{"episode_id", r.episode_id},
                   {"scene_id", r.scene_id},
                   {"metrics", episodeMetricsJson(r.metrics)},
                   {"stop_called", r.stop_called},
                   {"actions", r.actions},
                   {"path", path},
                   {"path_distance", r.path_distance},
                   {"move_ends", r.move_ends},
                   {"steps", steps},
                   {"navigator", statsJson(r.navigator)},
                   {"seconds", r.seconds}};
  for (size_t i = 0; i < r.steps.size(); ++i)
    if (r.steps[i].decision.kind == Decision::Kind::kBacktrack ||
        r.steps[i].decision.kind == Decision::Kind::kReverse)
      j["steps"][i]["backtrack_to"] = {{"history_step", r.steps[i].decision.backtrack_to},
                                       {"position", core::vec3Json(r.steps[i].backtrack_target)}};
  return j;
}

// Reads the finished lines of episodes.jsonl (last line per id wins); truncates a torn last
// line (a kill during the append) so the next append starts clean.
std::map<std::string, nlohmann::json> readDone(const fs::path& file) {
  std::map<std::string, nlohmann::json> done;
  if (!fs::exists(file)) return done;
  std::string text = core::readFile(file);
  const auto end = text.rfind('\n');
  const size_t keep = end == std::string::npos ? 0 : end + 1;
  if (keep != text.size()) {
    spdlog::warn("{}: dropping a torn last line ({} bytes) from an interrupted run", file.string(),
                 text.size() - keep);
    fs::resize_file(file, keep);
    text.resize(keep);
  }
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line.empty()) continue;
    try {
      auto j = nlohmann::json::parse(line);
      const std::string id = j.at("episode_id").get<std::string>();
      if (!j.contains("error")) {  // typed now, so a wrong-typed field names this line, not later
        episodeMetricsFromJson(j.at("metrics"));
        statsFromJson(j.value("navigator", nlohmann::json()));
      }
      done[id] = std::move(j);
    } catch (const nlohmann::json::exception& e) {
      throw core::InputError(file.string() + " line " + std::to_string(line_no) +
                             " is not an episode record: " + e.what());
    }
  }
  return done;
}

// One writer appends whole lines and flushes them to disk before the next.
class JsonlAppender {
 public:
  explicit JsonlAppender(const fs::path& path)
      : path_(path), kill_point_("append:" + path.filename().string()) {
    file_ = std::fopen(path.c_str(), "ab");
    if (!file_) throw core::EnvironmentError("cannot open " + path.string() + " for appending");
  }
  ~JsonlAppender() {
    if (file_) std::fclose(file_);
  }
  void append(const nlohmann::json& record) {
    const std::string line = record.dump() + "\n";
    const size_t half = line.size() / 2;  // two writes, so a kill test can tear a line
    std::lock_guard<std::mutex> lock(mutex_);
    bool ok = std::fwrite(line.data(), 1, half, file_) == half && std::fflush(file_) == 0;
    if (ok) core::killPoint(kill_point_);
    ok = ok &&
         std::fwrite(line.data() + half, 1, line.size() - half, file_) == line.size() - half &&
         std::fflush(file_) == 0 && ::fsync(fileno(file_)) == 0;
    if (!ok)
      throw core::EnvironmentError("cannot append to " + path_.string() + ": " +
                                   std::strerror(errno) +
                                   " (the torn line is dropped when the run resumes)");
  }

 private:
  fs::path path_;
  std::string kill_point_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};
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

VlnEvalSummary runVlnEvaluation(const VlnEvalConfig& c, const fs::path& out_dir) {
  const auto all = loadEpisodes(c.episodes_file, c.gt_file);
  const auto episodes = selectEpisodes(all, c.subset);
  std::unique_ptr<model::WaypointModel> model;
  std::unique_ptr<model::PanoramaPredictor> predictor;
  RunnerConfig runner = c.runner;
  model::RigAdaptation adapted;
  if (runner.candidates == CandidateSource::kPredicted) {
    const auto checkpoint = model::loadCheckpoint(c.checkpoint);
    model = model::modelFromCheckpoint(checkpoint, c.precision);
    adapted = model::adaptRig(*model, checkpoint, runner.rig);
    if (const auto what = adapted.describe(runner.rig); !what.empty())
      spdlog::warn("eval_vln: {}", what);
    model::PanoramaPredictorOptions po;
    po.max_batch = c.batch_panoramas;
    predictor = std::make_unique<model::PanoramaPredictor>(*model, po);
  }
  fs::create_directories(out_dir);
  const fs::path jsonl = out_dir / "episodes.jsonl";
  auto done = readDone(jsonl);
  std::vector<const Episode*> todo;
  VlnEvalSummary summary;
  for (const auto& e : episodes) {
    auto it = done.find(e.id);
    if (it != done.end() && !it->second.contains("error"))
      ++summary.skipped;
    else
      todo.push_back(&e);
  }
  if (c.navigator.type == "landmark")
    spdlog::info(
        "eval_vln: navigator landmark (the offline text heuristic; no MLLM is configured)");
  if (summary.skipped)
    spdlog::info("eval_vln: resuming, {} of {} episodes already done", summary.skipped,
                 episodes.size());
  spdlog::info("eval_vln: {} episodes, protocol {}, navigator {}, {} candidates, {} worker(s)",
               todo.size(), protocolName(c.runner.protocol), c.navigator.type,
               candidateSourceName(c.runner.candidates), c.workers);
  NavigatorContext context;
  context.tagger = makeTagger(c.navigator.tagger);  // one per run (a tagging model loads once)
  if (c.navigator.type == "mllm") {
    context.llm = std::make_shared<llm::Client>(c.llm);
    context.trace_dir = out_dir / "traces";
    spdlog::info("eval_vln: navigator mllm, model {} at {} (cache: {})", c.llm.model,
                 c.llm.base_url,
                 c.llm.cache == llm::CacheMode::kRead  ? "read"
                 : c.llm.cache == llm::CacheMode::kOff ? "off"
                                                       : "write");
  }
  SceneCacheOptions so;
  so.scenes_dir = c.scenes_dir;
  so.up_axis = c.up_axis;
  so.render_threads = 1;
  SceneCache scenes(so);
  JsonlAppender appender(jsonl);
  core::Progress progress("eval_vln", static_cast<int64_t>(todo.size()), "episode", 5.0);
  std::atomic<size_t> next{0};
  std::mutex done_mutex;
  std::exception_ptr fatal;
  auto worker = [&] {
    auto navigator = makeNavigator(c.navigator, context);
    while (true) {
      const size_t i = next++;
      if (i >= todo.size()) return;
      const Episode& e = *todo[i];
      nlohmann::json record;
      try {
        const auto scene = scenes.get(e.scene_id);
        const bool vis = static_cast<int>(i) < c.vis_episodes;
        RunnerConfig episode_runner = runner;
        if (vis) episode_runner.keep_panorama_px = c.vis_panorama_px;
        const auto result = runEpisode(e, *scene, predictor.get(), *navigator, episode_runner);
        record = resultJson(result);
        record["instruction"] = e.instruction;
        if (vis) {
          const std::string name = episodeFileName(e.id);
          core::writePng(out_dir / "vis" / (name + ".png"),
                         topDownMap(*scene, e, result, c.runner.success_radius));
          for (size_t k = 0; k < result.steps.size(); ++k)
            if (!result.steps[k].panorama.empty()) {
              const auto jpg = core::encodeRgb(result.steps[k].panorama, ".jpg", 80);
              core::writeFileAtomic(out_dir / "vis" / name / ("step" + std::to_string(k) + ".jpg"),
                                    std::string(jpg.begin(), jpg.end()));
            }
        }
      } catch (const core::InputError& err) {  // this episode's input: record it, run the rest
        spdlog::error("episode {}: {}", e.id, err.what());
        record = {{"episode_id", e.id}, {"scene_id", e.scene_id}, {"error", err.what()}};
      } catch (const llm::LlmError& err) {
        // A request that failed (retries spent, too large, refused) fails this episode; a rerun
        // retries it. A fatal one (key, quota, URL, cache miss) would fail every episode: stop.
        spdlog::error("episode {}: LLM: {}", e.id, err.what());
        record = {{"episode_id", e.id},
                  {"scene_id", e.scene_id},
                  {"error", std::string("LLM: ") + err.what()},
                  {"error_kind", llm::failureKindName(err.kind())}};
        if (err.kind() == llm::FailureKind::kFatal) {
          appender.append(record);
          std::lock_guard<std::mutex> lock(done_mutex);
          if (!fatal)
            fatal = std::make_exception_ptr(core::InputError(std::string("LLM: ") + err.what()));
          next = todo.size();
          return;
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(done_mutex);
        if (!fatal) fatal = std::current_exception();
        next = todo.size();
        return;
      }
      appender.append(record);
      {
        std::lock_guard<std::mutex> lock(done_mutex);
        done[e.id] = record;
        ++summary.ran_now;
      }
      progress.advance();
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < c.workers; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (fatal) std::rethrow_exception(fatal);
  // Metrics over the selected episodes, in episode order (independent of worker timing).
  eval::VlnMetricsAccumulator acc;
  NavigatorStats stats;
  for (const auto& e : episodes) {
    const auto it = done.find(e.id);
    if (it == done.end()) continue;
    if (it->second.contains("error")) {
      ++summary.num_failed;
      continue;
    }
    acc.add(episodeMetricsFromJson(it->second.at("metrics")));
    stats += statsFromJson(it->second.value("navigator", nlohmann::json()));
  }
  summary.navigator = stats;
  summary.metrics = acc.result();
  const auto& m = summary.metrics;
  core::writeJsonAtomic(
      out_dir / "metrics.json",
      {{"TL", m.tl},
       {"NE", m.ne},
       {"OSR", m.osr},
       {"SR", m.sr},
       {"SPL", m.spl},
       {"nDTW", m.ndtw},
       {"SDTW", m.sdtw},
       {"collisions", m.collisions},
       {"collision_count", m.collision_count},
       {"num_episodes", m.num_episodes},
       {"num_failed", summary.num_failed},
       {"protocol", protocolName(c.runner.protocol)},
       {"success_radius", c.runner.success_radius},
       {"navigator", c.navigator.type},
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
       {"camera_rig",
        nlohmann::json::parse(adapted.toJson(
            c.runner.rig, model ? model->config().input_adapter : model::InputAdapter::kResize))},
       {"navigator_stats", statsJson(stats)},
       {"llm", c.navigator.type == "mllm"
                   ? nlohmann::json{{"model", c.llm.model},
                                    {"base_url", c.llm.base_url},
                                    {"prompt_tokens", stats.prompt_tokens},
                                    {"completion_tokens", stats.completion_tokens},
                                    {"cost_usd", stats.cost_usd}}
                   : nlohmann::json()}});
  core::writeFileAtomic(out_dir / "table.md", vlnTable({{c.navigator.type, m}}, c.runner.protocol));
  return summary;
}

}  // namespace smartway::nav
