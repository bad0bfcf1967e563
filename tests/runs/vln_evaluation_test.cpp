#include "runs/vln_evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "nav/fixture.h"

namespace smartway::runs {
namespace {
using namespace smartway::nav;
namespace fs = std::filesystem;

VlnEvalConfig config(NavigatorType navigator = NavigatorType::kOracle) {
  const auto& w = fixture::world();
  VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.scenes();
  c.runner.candidates = CandidateSource::kGraph;
  c.runner.max_navigator_steps = 10;
  c.navigator.type = navigator;
  return c;
}

// config() on `episodes`, written to dir/val.json.gz and its gt file.
VlnEvalConfig configOn(const std::vector<Episode>& episodes, const fs::path& dir) {
  auto c = config();
  c.episodes_file = dir / "val.json.gz";
  c.gt_file = dir / "val_gt.json.gz";
  writeEpisodes(episodes, c.episodes_file, c.gt_file);
  return c;
}

nlohmann::json metricsOf(const fs::path& dir) {
  auto m = core::readJson(dir / "metrics.json");
  return m;
}

TEST(VlnEvaluation, WritesEpisodesMetricsAndTheTable) {
  smartway::testing::TempDir dir;
  const auto s = runVlnEvaluation(config(), dir.path());
  const auto n = static_cast<int64_t>(fixture::world().episodes.size());
  EXPECT_EQ(s.metrics.num_episodes, n);
  const auto m = metricsOf(dir.path());
  for (const char* key :
       {"TL", "NE", "OSR", "SR", "SPL", "nDTW", "SDTW", "collisions", "num_episodes", "num_failed"})
    EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_EQ(m.at("num_failed"), 0);
  EXPECT_EQ(m.at("protocol"), "opennav");
  std::ifstream in(dir / "episodes.jsonl");
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_FALSE(j.at("path").empty());
    EXPECT_FALSE(j.at("steps").empty());
    ++lines;
  }
  EXPECT_EQ(lines, n);
  EXPECT_TRUE(fs::exists(dir / "table.md"));
  int pictures = 0;
  for (const auto& f : fs::directory_iterator(dir / "vis"))
    pictures += f.path().extension() == ".png";
  EXPECT_EQ(pictures, std::min<int>(20, static_cast<int>(n)));
}

TEST(VlnEvaluation, TwoWorkersAndAResumedRunGiveTheSameMetrics) {
  smartway::testing::TempDir dir;
  auto c = config(NavigatorType::kRandom);
  c.vis_episodes = 1;
  runVlnEvaluation(c, dir / "one");
  c.workers = 2;
  runVlnEvaluation(c, dir / "two");
  // Interrupted: two episodes, a torn line from a kill during an append, then the rest.
  auto partial = c;
  partial.subset.limit = 2;
  runVlnEvaluation(partial, dir / "resumed");
  { std::ofstream(dir / "resumed/episodes.jsonl", std::ios::app) << "{\"episode_id\": \"torn"; }
  const auto s = runVlnEvaluation(c, dir / "resumed");
  EXPECT_EQ(s.skipped, 2);
  EXPECT_EQ(s.ran_now, static_cast<int>(fixture::world().episodes.size()) - 2);
  const auto a = metricsOf(dir / "one"), b = metricsOf(dir / "two"), r = metricsOf(dir / "resumed");
  for (const char* key :
       {"TL", "NE", "OSR", "SR", "SPL", "nDTW", "SDTW", "collisions", "num_episodes"}) {
    EXPECT_EQ(a.at(key), b.at(key)) << key;
    EXPECT_EQ(a.at(key), r.at(key)) << key;
  }
  std::ifstream in(dir / "resumed/episodes.jsonl");
  std::set<std::string> ids;
  for (std::string line; std::getline(in, line);)
    EXPECT_TRUE(ids.insert(nlohmann::json::parse(line).at("episode_id")).second);
  EXPECT_EQ(ids.size(), fixture::world().episodes.size());  // none lost, none twice
  std::vector<std::string> pictures;  // the first selected episode's, as in the straight run
  for (const auto& f : fs::directory_iterator(dir / "resumed/vis"))
    if (f.path().extension() == ".png") pictures.push_back(f.path().filename().string());
  EXPECT_EQ(pictures,
            std::vector<std::string>{episodeFileName(fixture::world().episodes[0].id) + ".png"});
}

// metrics.json's steps_taken is the mean of the records'; a folder whose records predate the
// count resumes with it counted from their actions and steps, by the run's protocol.
TEST(VlnEvaluation, RecordsWithoutStepsTakenResumeWithItCounted) {
  for (const auto protocol : {Protocol::kOpenNav, Protocol::kVlnce}) {
    smartway::testing::TempDir dir;
    auto c = config(NavigatorType::kRandom);
    c.runner.protocol = protocol;
    c.runner.max_navigator_steps = 2;  // some episodes end by the budget, some by STOP
    c.runner.max_actions = 30;
    c.vis_episodes = 0;
    runVlnEvaluation(c, dir.path());
    const double counted = metricsOf(dir.path()).at("steps_taken").get<double>();
    EXPECT_GT(counted, 1.0) << protocolName(protocol);
    std::string old_lines;
    std::set<bool> endings;
    {
      std::ifstream in(dir / "episodes.jsonl");
      for (std::string line; std::getline(in, line);) {
        auto j = nlohmann::json::parse(line);
        ASSERT_TRUE(j.at("metrics").contains("steps_taken"));
        j["metrics"].erase("steps_taken");
        endings.insert(j.at("stop_called").get<bool>());
        old_lines += j.dump() + "\n";
      }
    }
    EXPECT_EQ(endings.size(), 2u) << protocolName(protocol);
    core::writeFileAtomic(dir / "episodes.jsonl", old_lines);
    const auto s = runVlnEvaluation(c, dir.path());
    EXPECT_EQ(s.ran_now, 0) << protocolName(protocol);
    EXPECT_DOUBLE_EQ(s.metrics.steps_taken, counted) << protocolName(protocol);
    EXPECT_DOUBLE_EQ(metricsOf(dir.path()).at("steps_taken").get<double>(), counted);
  }
}

// Episodes run in habitat's order, grouped by scene with the scenes in the order of their first
// episode and file order within one, whatever order the file has them in; the metrics are those
// of the file's own order.
TEST(VlnEvaluation, EpisodesRunGroupedByScene) {
  smartway::testing::TempDir dir;
  auto episodes = fixture::world().episodes;
  std::reverse(episodes.begin(), episodes.end());
  std::rotate(episodes.begin(), episodes.begin() + 1, episodes.end());  // scenes interleave
  std::vector<std::string> scenes;  // in order of first appearance
  for (const auto& e : episodes)
    if (std::find(scenes.begin(), scenes.end(), e.scene_id) == scenes.end())
      scenes.push_back(e.scene_id);
  ASSERT_GE(scenes.size(), 2u);
  ASSERT_NE(scenes.front(), *std::min_element(scenes.begin(), scenes.end()))
      << "the first scene to appear must not be the first by id, or this test cannot tell the two "
         "orders apart";
  runVlnEvaluation(config(), dir / "file_order");
  runVlnEvaluation(configOn(episodes, dir.path()), dir / "mixed");
  std::vector<std::pair<std::string, std::string>> ran;  // (scene, episode) in run order
  std::ifstream in(dir / "mixed/episodes.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    ran.emplace_back(j.at("scene_id"), j.at("episode_id"));
  }
  std::vector<std::pair<std::string, std::string>> expected;
  for (const auto& scene : scenes)
    for (const auto& e : episodes)
      if (e.scene_id == scene) expected.emplace_back(e.scene_id, e.id);
  EXPECT_EQ(ran, expected);
  const auto a = metricsOf(dir / "file_order"), b = metricsOf(dir / "mixed");
  for (const char* key : {"TL", "NE", "OSR", "SR", "SPL", "nDTW", "SDTW", "num_episodes"})
    EXPECT_NEAR(a.at(key).get<double>(), b.at(key).get<double>(), 1e-9)
        << key;  // the means sum in file order
}

// Each scene's navmesh file is part of what a resume must keep, and metrics.json says which
// navmesh every scene ran on: its file, or one built from the mesh.
TEST(VlnEvaluation, EachSceneNavmeshIsASettingAndMetricsNameIt) {
  smartway::testing::TempDir dir;
  fs::copy(fixture::world().scenes(), dir / "scenes");
  auto c = config();
  c.scenes_dir = dir / "scenes";
  std::set<std::string> scenes;
  for (const auto& e : fixture::world().episodes) scenes.insert(e.scene_id);
  ASSERT_GE(scenes.size(), 2u);
  const auto files = vlnResultSettings(c).content_files;
  ASSERT_EQ(files.size(), scenes.size());
  for (const auto& scene : scenes)
    EXPECT_EQ(files.at("navmesh of " + scene), dir / "scenes" / (scene + ".navmesh")) << scene;
  const std::string built = *scenes.begin();
  fs::remove(dir / "scenes" / (built + ".navmesh"));
  runVlnEvaluation(c, dir / "run");
  const auto navmesh = metricsOf(dir / "run").at("navmesh");
  ASSERT_EQ(navmesh.size(), scenes.size());
  for (const auto& scene : scenes)
    EXPECT_EQ(navmesh.at(scene),
              scene == built ? "built" : (dir / "scenes" / (scene + ".navmesh")).string());
}

// Valid JSON, wrong type: an InputError naming the file and line, before any episode runs.
TEST(VlnEvaluation, AWrongTypedRecordInEpisodesJsonlNamesItsFileAndLine) {
  smartway::testing::TempDir dir;
  auto c = config(NavigatorType::kRandom);
  c.subset.limit = 2;
  runVlnEvaluation(c, dir / "run");
  const fs::path jsonl = dir / "run/episodes.jsonl";
  std::string text = core::readFile(jsonl);
  const size_t tl = text.find("\"TL\":", text.find('\n'));  // the second record's TL
  ASSERT_NE(tl, std::string::npos);
  text.replace(tl, text.find(',', tl) - tl, "\"TL\":\"oops\"");
  smartway::testing::writeText(jsonl, text);
  try {
    runVlnEvaluation(c, dir / "run");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("episodes.jsonl line 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(core::readFile(jsonl), text);  // nothing lost
}

TEST(VlnEvaluation, AMissingSceneFailsItsEpisodesOnly) {
  smartway::testing::TempDir dir;
  auto episodes = fixture::world().episodes;
  episodes[0].scene_id = "house_999999";
  auto c = configOn(episodes, dir.path());
  const auto s = runVlnEvaluation(c, dir / "run");
  EXPECT_EQ(s.num_failed, 1);
  EXPECT_EQ(s.metrics.num_episodes, static_cast<int64_t>(episodes.size()) - 1);
  EXPECT_EQ(metricsOf(dir / "run").at("num_failed"), 1);
  std::ifstream in(dir / "run/episodes.jsonl");
  bool named = false;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("error"))
      named = j.at("error").get<std::string>().find("house_999999") != std::string::npos;
  }
  EXPECT_TRUE(named);
  EXPECT_NO_THROW(throwIfNothingFinished(s));  // the others finished: a table to report
  EXPECT_NE(
      core::readFile(dir / "run/table.md")
          .find("1 of " + std::to_string(episodes.size()) + " episodes failed and are left out"),
      std::string::npos);
}

// Every episode failed: no table to report, and the exit says whose fault it was.
TEST(VlnEvaluation, ARunWhoseEveryEpisodeFailedIsAnError) {
  smartway::testing::TempDir dir;
  auto episodes = fixture::world().episodes;
  episodes.resize(3);
  for (auto& e : episodes) e.start_position = {1000.f, 0.f, 1000.f};
  auto c = configOn(episodes, dir.path());
  const auto s = runVlnEvaluation(c, dir / "run");
  EXPECT_EQ(s.num_failed, 3);
  EXPECT_EQ(metricsOf(dir / "run").at("num_failed"),
            3);  // still written: the errors are its record
  try {
    throwIfNothingFinished(s);
    FAIL();
  } catch (const core::InputError& e) {  // each failed on its input: exit 2
    const std::string what = e.what();
    EXPECT_NE(what.find("every one of the 3"), std::string::npos) << what;
    EXPECT_NE(what.find("episode " + episodes[0].id + ": "), std::string::npos) << what;
    EXPECT_NE(what.find("off the navmesh"), std::string::npos) << what;
  }
  VlnEvalSummary llm = s;
  llm.llm_failed = 1;  // an LLM request failed one: a runtime failure, exit 1
  try {
    throwIfNothingFinished(llm);
    FAIL();
  } catch (const core::InputError&) {
    FAIL() << "an LLM failure is not bad input";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("every one of the 3"), std::string::npos);
  }
}

// Checked before the first episode, not when a scene comes up hours in: a scenes_dir holding
// none of the scenes, a corrupt navmesh file and an id leaving scenes_dir run nothing.
TEST(VlnEvaluation, ScenesThatCannotRunAreRefusedBeforeAnyEpisode) {
  smartway::testing::TempDir dir;
  const auto expectRefused = [&](const VlnEvalConfig& c, const std::string& said) {
    try {
      runVlnEvaluation(c, dir / "run");
      ADD_FAILURE() << "not refused: " << said;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(said), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "run/episodes.jsonl")) << said;
  };
  auto c = config();
  c.scenes_dir = dir / "empty";
  fs::create_directories(c.scenes_dir);
  expectRefused(c, "none of the");
  // A copy of the scenes with one navmesh file cut short.
  c.scenes_dir = dir / "scenes";
  fs::copy(config().scenes_dir, c.scenes_dir, fs::copy_options::recursive);
  const std::string scene = fixture::world().episodes.front().scene_id;
  const fs::path navmesh = c.scenes_dir / (scene + ".navmesh");
  const std::string bytes = core::readFile(navmesh);
  smartway::testing::writeText(navmesh, bytes.substr(0, bytes.size() / 2));
  expectRefused(c, "the navmesh of scene " + scene + " is unreadable");
  fs::remove(navmesh);  // moved away: built from the mesh, and the run goes on
  auto episodes = fixture::world().episodes;
  episodes.resize(1);
  episodes[0].scene_id = "../" + episodes[0].scene_id;
  const auto escaping = configOn(episodes, dir.path());
  expectRefused(escaping, "would leave scenes_dir");
  c.subset.limit = 1;
  EXPECT_EQ(runVlnEvaluation(c, dir / "run").metrics.num_episodes, 1);
  EXPECT_EQ(metricsOf(dir / "run").at("navmesh").at(scene), "built");
}

TEST(VlnEvaluation, BatchSizeAndPrecisionAreConfigValues) {
  const std::string base = "episodes: {file: e.json.gz, scenes_dir: s}\nvln: {candidates: graph";
  const auto ok =
      core::Config::fromString(base + ", batch_panoramas: 4}\nprecision: {rgb: int8}\n");
  const auto c = VlnEvalConfig::fromConfig(ok.root());
  EXPECT_EQ(c.batch_panoramas, 4);
  ASSERT_TRUE(c.precision.has_value());
  EXPECT_EQ(c.precision->rgb, model::Precision::kInt8);
  EXPECT_FALSE(VlnEvalConfig::fromConfig(core::Config::fromString(base + "}\n").root())
                   .precision.has_value());
  EXPECT_THROW(VlnEvalConfig::fromConfig(
                   core::Config::fromString(base + ", batch_panoramas: 257}\n").root()),
               core::ConfigError);
  EXPECT_THROW(VlnEvalConfig::fromConfig(
                   core::Config::fromString(base + "}\nprecision: {rgb: int4}\n").root()),
               core::ConfigError);
}

TEST(VlnEvaluation, RendersTakeTheCoresTheWorkersLeave) {
  EXPECT_EQ(renderThreadsPerWorker(2, 1), 2);
  EXPECT_EQ(renderThreadsPerWorker(2, 2), 1);
  EXPECT_EQ(renderThreadsPerWorker(2, 8), 1);
  EXPECT_EQ(renderThreadsPerWorker(16, 3), 5);
  EXPECT_EQ(renderThreadsPerWorker(1, 1), 1);
}

TEST(VlnEvaluation, ShippedConfigsResolve) {
  int checked = 0;
  std::vector<std::string> names{"configs/smoke/eval_vln.yaml"};
  for (const auto& f : fs::directory_iterator("configs/vln"))
    if (f.path().filename() != "gen_episodes.yaml") names.push_back(f.path().string());
  for (const auto& name : names) {
    const auto cfg = core::Config::fromFile(name);
    cfg.root().getInt("threads", 0);
    const auto c = VlnEvalConfig::fromConfig(cfg.root());
    EXPECT_NO_THROW(cfg.checkAllKeysUsed()) << name;
    EXPECT_FALSE(c.episodes_file.empty()) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 11);
  const auto smartway =
      VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/smartway.yaml").root());
  EXPECT_EQ(smartway.runner.protocol, Protocol::kSmartway);
  EXPECT_EQ(smartway.runner.max_navigator_steps, 20);
  EXPECT_EQ(smartway.navigator.style, PromptStyle::kSmartway);
  EXPECT_EQ(smartway.llm.jpeg_quality, 75);
  EXPECT_EQ(
      VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/smartway_r2r_ce.yaml").root())
          .runner.protocol,
      Protocol::kSmartway);
  const auto robot =
      VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/robot.yaml").root());
  EXPECT_EQ(robot.runner.success_radius, 2.0);      // the paper's real-world radius
  EXPECT_EQ(robot.runner.max_navigator_steps, 20);  // SmartWay-Code's loop, not opennav's 6
  EXPECT_EQ(robot.runner.stop_from_step, 2);
  EXPECT_TRUE(robot.runner.metricRules().success_needs_stop);
  EXPECT_NE(robot.checkpoint.string().find("train_turtlebot"),
            std::string::npos);  // the robot-matched predictor
  EXPECT_EQ(VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/robot_mllm.yaml").root())
                .navigator.type,
            NavigatorType::kMllm);
  const auto mllm =
      VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/mllm.yaml").root());
  EXPECT_EQ(mllm.navigator.type, NavigatorType::kMllm);
  EXPECT_EQ(mllm.llm.model, "gpt-4o-2024-08-06");
  EXPECT_EQ(mllm.llm.api_key_env, "OPENAI_API_KEY");
  const auto local =
      VlnEvalConfig::fromConfig(core::Config::fromFile("configs/vln/mllm_local.yaml").root());
  EXPECT_EQ(local.llm.base_url, "http://localhost:8000/v1");
  EXPECT_EQ(local.llm.api_key_env, "");
  EXPECT_FALSE(local.llm.structured_output);
  eval::VlnMetrics m;
  m.sr = 40;
  m.ne = 2.5;
  m.num_episodes = 25;
  EXPECT_EQ(vlnTable({{"landmark", m}}, Protocol::kRobot),
            "| method | SR | NE | episodes |\n| --- | --- | --- | --- |\n"
            "| landmark | 40.0 | 2.50 | 25 |\n");
  // Predicted candidates without a checkpoint name the key to set.
  const auto bad = core::Config::fromString(
      "episodes: {file: a, scenes_dir: b}\nvln: {candidates: predicted}\n");
  EXPECT_THROW(VlnEvalConfig::fromConfig(bad.root()), core::ConfigError);
}

}  // namespace
}  // namespace smartway::runs
