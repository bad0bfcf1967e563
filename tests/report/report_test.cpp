// The report through a real headless browser (Debian's chromium): it renders without script
// errors, its tables hold the values of the run's metrics.json files, and choosing another
// episode in the viewer changes what is shown.
#include "report/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "nav/fixture.h"
#include "runs/vln_evaluation.h"
#include "testing/llm_server.h"
#include "testing/support.h"

namespace smartway::report {
namespace {
namespace fs = std::filesystem;
using smartway::testing::runCommand;

// A run folder as the demo leaves it: two real eval_vln runs (one with the MLLM navigator and
// its traces) and the waypoint files the demo's earlier stages write.
// The demo's oracle run over the fixture's first three episodes.
runs::VlnEvalConfig oracleGraphConfig() {
  const auto& w = nav::fixture::world();
  runs::VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.scenes();
  c.runner.candidates = nav::CandidateSource::kGraph;
  c.runner.max_navigator_steps = 4;
  c.runner.rig.rgb = {64, 64, 90};
  c.subset.limit = 3;
  c.vis_episodes = 3;
  c.vis_panorama_px = 32;
  c.navigator.type = nav::NavigatorType::kOracle;
  return c;
}

struct DemoRun {
  smartway::testing::TempDir dir;
  ReportSummary report() const {
    ReportConfig c;
    c.run_dir = dir.path();
    return writeReport(c);
  }
  DemoRun() {
    auto c = oracleGraphConfig();
    runs::runVlnEvaluation(c, dir / "vln" / "oracle_graph");
    smartway::testing::LlmTestServer server({smartway::testing::chatReply("Action: A", 700, 20)});
    c.navigator = nav::NavigatorConfig::ofType(nav::NavigatorType::kMllm);
    c.navigator.tagger.image_px = 32;
    c.llm.base_url = server.baseUrl();
    c.llm.api_key_env = "";
    c.llm.cache = llm::CacheMode::kOff;
    runs::runVlnEvaluation(c, dir / "vln" / "mllm_graph");
    c.navigator = nav::NavigatorConfig::ofType(
        nav::NavigatorType::kOracle);  // a robot-protocol run: Table IV
    c.runner.protocol = nav::Protocol::kRobot;
    c.runner.success_radius = 2.0;
    c.vis_episodes = 0;
    runs::runVlnEvaluation(c, dir / "vln" / "robot_oracle_graph");
    core::writeJsonAtomic(dir / "eval_turtlebot" / "metrics.json",
                          {{"open_pct", 77.25}, {"chamfer", 1.11}, {"num_samples", 40}});
    core::writeJsonAtomic(dir / "eval_turtlebot" / "baselines.json",
                          {{"free_space", {{"open_pct", 55.5}, {"chamfer", 1.75}}}});
    core::writeJsonAtomic(dir / "eval_turtlebot_habitat_predictor" / "metrics.json",
                          {{"open_pct", 61.0}, {"chamfer", 2.5}});
    core::writeJsonAtomic(dir / "eval" / "metrics.json", {{"num_delta_abs", 1.25},
                                                          {"open_pct", 81.5},
                                                          {"wayscore", 0.71},
                                                          {"chamfer", 0.93},
                                                          {"hausdorff", 2.4},
                                                          {"num_samples", 66}});
    core::writeJsonAtomic(
        dir / "eval" / "baselines.json",
        {{"uniform_prior", {{"num_delta_abs", 2.0}, {"open_pct", 29.1}, {"chamfer", 1.52}}},
         {"protocol", "default"}});
    core::writeJsonAtomic(dir / "waypoints" / "metrics.json",
                          {{"samples_per_split", {{"train", 400}}},
                           {"waypoints_per_viewpoint", {{"train", 3.45}}},
                           {"graph", {{"viewpoints", 500}, {"mean_degree", 3.6}}}});
    smartway::testing::writeText(dir / "commands.jsonl",
                                 "{\"stage\": \"eval_vln oracle\", \"command\": "
                                 "\"build/bin/eval_vln --config x\", \"seconds\": 12.5}\n");
  }
};

void requireChromium() {
  ASSERT_EQ(runCommand("command -v chromium").exit_code, 0)
      << "chromium is missing: scripts/install_deps.sh installs it";
}

std::string dumpDom(const fs::path& html, const std::string& hash, const fs::path& profile,
                    std::string* log) {
  const std::string cmd =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--enable-logging=stderr --v=0 --user-data-dir=" +
      profile.string() + " --virtual-time-budget=10000 --dump-dom 'file://" +
      fs::absolute(html).string() + hash + "'";
  const auto r = runCommand(cmd + " 2>" + (profile / "stderr.txt").string());
  *log = fs::exists(profile / "stderr.txt") ? core::readFile(profile / "stderr.txt") : "";
  EXPECT_EQ(r.exit_code, 0) << *log;
  return r.output;
}

std::string rowOf(const std::string& dom, const std::string& run) {
  const size_t a = dom.find("<tr data-run=\"" + run + "\"");
  if (a == std::string::npos) return "";
  return dom.substr(a, dom.find("</tr>", a) - a);
}

std::string cell(const nlohmann::json& m, const char* key, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, m.at(key).get<double>());
  return std::string("data-key=\"") + key + "\">" + buf + "</td>";
}

std::string instructionShown(const std::string& dom) {
  const std::string open = "id=\"episode-instruction\">";
  const size_t a = dom.find(open);
  if (a == std::string::npos) return "";
  return dom.substr(a + open.size(), dom.find("</p>", a) - a - open.size());
}

TEST(Report, RendersInChromiumWithTheRunsNumbersAndAWorkingViewer) {
  ASSERT_NO_FATAL_FAILURE(requireChromium());
  DemoRun run;
  const auto s = run.report();
  EXPECT_EQ(s.navigation_rows, 2);
  EXPECT_EQ(s.waypoint_rows, 2);
  EXPECT_EQ(s.viewer_episodes, 6);
  const fs::path html = run.dir / "report.html";
  EXPECT_EQ(core::readFile(html).find("http"), std::string::npos)
      << "the report must not load anything from a network";

  smartway::testing::TempDir profile;
  std::string log;
  const std::string dom = dumpDom(html, "", profile.path(), &log);
  EXPECT_NE(dom.find("data-rendered=\"yes\""), std::string::npos) << log;
  EXPECT_NE(dom.find("<p id=\"errors\"></p>"), std::string::npos) << dom.substr(0, 2000);
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;

  for (const char* name : {"oracle_graph", "mllm_graph"}) {
    const auto m = core::readJson(run.dir / "vln" / name / "metrics.json");
    const std::string row = rowOf(dom, name);
    ASSERT_FALSE(row.empty()) << name;
    EXPECT_NE(row.find(cell(m, "SR", 1)), std::string::npos) << row;
    EXPECT_NE(row.find(cell(m, "NE", 2)), std::string::npos) << row;
    EXPECT_NE(row.find(cell(m, "SPL", 2)), std::string::npos) << row;
    EXPECT_NE(row.find(cell(m, "nDTW", 2)), std::string::npos) << row;
  }
  const auto wp = core::readJson(run.dir / "eval" / "metrics.json");
  EXPECT_NE(rowOf(dom, "trained").find(cell(wp, "open_pct", 2)), std::string::npos);
  EXPECT_NE(rowOf(dom, "trained").find(cell(wp, "chamfer", 2)), std::string::npos);
  EXPECT_NE(rowOf(dom, "published_nav_smartway").find("29.0"),
            std::string::npos);  // Table I, marked published
  EXPECT_NE(dom.find("mean degree 3.60"), std::string::npos);

  // The viewer: the first episode, then another one chosen through the selector.
  const std::string first = instructionShown(dom);
  const std::string other_dom = dumpDom(html, "#episode=4", profile.path(), &log);
  const std::string other = instructionShown(other_dom);
  const auto& episodes = nav::fixture::world().episodes;
  EXPECT_FALSE(first.empty());
  EXPECT_NE(first, other);
  EXPECT_NE(first.find(episodes[0].instruction.substr(0, 20)), std::string::npos) << first;
  EXPECT_NE(other_dom.find("mllm_graph / " + episodes[1].id), std::string::npos);
  EXPECT_NE(other_dom.find("Instruction: "), std::string::npos) << "the MLLM run's prompt is shown";
  EXPECT_NE(other_dom.find("class=\"marker"), std::string::npos)
      << "candidates drawn over the panorama";
  EXPECT_NE(other_dom.find("data-rendered=\"yes\""), std::string::npos);

  const std::string md = core::readFile(run.dir / "report.md");
  EXPECT_NE(md.find("| oracle_graph (oracle / graph / opennav) |"), std::string::npos) << md;
}

// scripts/report_screenshot.sh as the README runs it, in a folder laid out as the repository:
// the viewer alone at the top of a 1300 x 1500 picture, the episode index clamped to the list.
TEST(Report, ScreenshotScriptShowsTheViewerAlone) {
  ASSERT_NO_FATAL_FAILURE(requireChromium());
  DemoRun run;
  const auto s = run.report();
  ASSERT_LT(s.viewer_episodes, 62);  // the script's default episode is past the end
  smartway::testing::TempDir repo;
  fs::create_directories(repo / "scripts");
  fs::create_directories(repo / "runs" / "demo");
  fs::copy_file(smartway::testing::projectRoot() / "scripts" / "report_screenshot.sh",
                repo / "scripts" / "report_screenshot.sh");
  fs::copy_file(run.dir / "report.html", repo / "runs" / "demo" / "report.html");
  const auto r = runCommand("cd " + repo.path().string() + " && scripts/report_screenshot.sh 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto shot = core::readRgb(repo / "docs" / "report_viewer.png");
  ASSERT_EQ(shot.width, 1300);
  ASSERT_EQ(shot.height, 1500);
  EXPECT_FALSE(fs::exists(repo / "docs" / "report_viewer.png.tmp.png"));
  // The top-down map's reference green (runs/top_down.cpp) near the top: the viewer comes first.
  int green = 0;
  for (int y = 0; y < 700; ++y)
    for (int x = 0; x < shot.width; ++x)
      green += std::abs(shot.at(x, y, 0) - 40) < 25 && std::abs(shot.at(x, y, 1) - 170) < 25 &&
               std::abs(shot.at(x, y, 2) - 60) < 25;
  EXPECT_GT(green, 20);

  smartway::testing::TempDir profile;
  std::string log;
  const std::string dom =
      dumpDom(run.dir / "report.html", "#episode=62&only=viewer", profile.path(), &log);
  const size_t h1 = dom.find("<h1");
  ASSERT_NE(h1, std::string::npos);
  EXPECT_NE(dom.substr(h1, dom.find('>', h1) - h1).find("display: none"), std::string::npos)
      << "the rest of the report is hidden";
  const size_t viewer = dom.find("id=\"viewer-section\"");
  ASSERT_NE(viewer, std::string::npos);
  const size_t tag = dom.rfind('<', viewer);
  EXPECT_EQ(dom.substr(tag, dom.find('>', viewer) - tag).find("display: none"), std::string::npos);
  const auto& episodes = nav::fixture::world().episodes;
  EXPECT_NE(instructionShown(dom).find(episodes[2].instruction.substr(0, 20)), std::string::npos)
      << "the last episode (mllm_graph's third) is shown";
  EXPECT_NE(dom.find("mllm_graph / " + episodes[2].id), std::string::npos);

  // Another report, episode and picture, the paths from the current folder.
  const auto first = runCommand("cd " + run.dir.path().string() + " && " + repo.path().string() +
                                "/scripts/report_screenshot.sh report.html 0 shots/first.png 2>&1");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(core::readRgb(run.dir / "shots" / "first.png").width, 1300);

  const auto missing =
      runCommand(repo.path().string() + "/scripts/report_screenshot.sh /nonexistent.html 2>&1");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no report at /nonexistent.html"), std::string::npos);
  const auto bad_episode = runCommand(repo.path().string() + "/scripts/report_screenshot.sh " +
                                      (run.dir / "report.html").string() + " -1 2>&1");
  EXPECT_EQ(bad_episode.exit_code, 2) << bad_episode.output;
}

TEST(Report, TableIVHoldsTheRobotRunsBesideThePublishedRowsAndResultsComeFirst) {
  DemoRun run;
  const auto s = run.report();
  EXPECT_EQ(s.robot_rows, 1);
  EXPECT_EQ(s.robot_waypoint_rows, 3);  // robot-matched, free space, habitat predictor
  const std::string html = core::readFile(run.dir / "report.html");
  const auto m = core::readJson(run.dir / "vln/robot_oracle_graph/metrics.json");
  const std::string row = rowOf(html, "robot_oracle_graph");
  ASSERT_FALSE(row.empty());
  EXPECT_NE(row.find(cell(m, "SR", 1)), std::string::npos) << row;
  EXPECT_NE(row.find(cell(m, "NE", 2)), std::string::npos) << row;
  const size_t table4 = html.find("id=\"robot-table\""),
               table1 = html.find("id=\"navigation-table\"");
  ASSERT_NE(table4, std::string::npos);
  EXPECT_GT(html.find("data-run=\"robot_oracle_graph\""), table4);  // in Table IV, not Table I
  EXPECT_LT(html.find("data-run=\"oracle_graph\""), table4);
  EXPECT_GT(table4, table1);
  EXPECT_NE(rowOf(html, "published_robot_smartway").find("36.0"), std::string::npos);
  EXPECT_NE(rowOf(html, "published_robot_smartway").find("3.06"), std::string::npos);
  EXPECT_NE(rowOf(html, "published_robot_no_backtrack").find("3.28"), std::string::npos);
  EXPECT_NE(rowOf(html, "published_robot_smartway").find("published, real TurtleBot 4"),
            std::string::npos);
  EXPECT_NE(rowOf(html, "turtlebot_trained").find("77.25"), std::string::npos);
  EXPECT_NE(rowOf(html, "turtlebot_habitat_trained").find("61.00"), std::string::npos);
  EXPECT_LT(html.find("id=\"viewer-section\""),
            html.find("<h2>What ran</h2>"));  // results, then the stages
  const std::string md = core::readFile(run.dir / "report.md");
  EXPECT_NE(md.find("## Navigation on the robot (Table IV layout"), std::string::npos) << md;
  EXPECT_NE(md.find("| SmartWay (published, real TurtleBot 4) | 36.0 | 3.06 |"), std::string::npos)
      << md;
  EXPECT_LT(md.find("## Navigation (Table I layout"), md.find("## Stages"));
}

// A run measured on navmeshes built from the meshes (no navmesh file beside them) says so in
// its row; one on the scenes' own navmesh files says nothing.
TEST(Report, ARowSaysWhenItsNavmeshesWereBuilt) {
  DemoRun run;
  const auto& w = nav::fixture::world();
  fs::copy(w.scenes(), run.dir / "scenes");
  const std::string built = w.episodes.front().scene_id;
  fs::remove(run.dir / "scenes" / (built + ".navmesh"));
  auto vln = oracleGraphConfig();
  vln.scenes_dir = run.dir / "scenes";
  vln.vis_episodes = 0;
  runs::runVlnEvaluation(vln, run.dir / "vln" / "built_graph");
  const auto m = core::readJson(run.dir / "vln" / "built_graph" / "metrics.json");
  ASSERT_EQ(m.at("navmesh").at(built), "built");
  const size_t scenes = m["navmesh"].size();
  run.report();
  const std::string html = core::readFile(run.dir / "report.html");
  EXPECT_NE(rowOf(html, "built_graph")
                .find("navmesh built from the mesh in 1 of " + std::to_string(scenes) + " scenes"),
            std::string::npos)
      << rowOf(html, "built_graph");
  EXPECT_EQ(rowOf(html, "oracle_graph").find("navmesh built"), std::string::npos);
  EXPECT_NE(core::readFile(run.dir / "report.md").find("navmesh built from the mesh in 1 of"),
            std::string::npos);
}

// A run whose metrics leave failed episodes out says how many; a whole run says nothing.
TEST(Report, ARowSaysHowManyEpisodesFailed) {
  DemoRun run;
  const auto& w = nav::fixture::world();
  fs::copy(w.scenes(), run.dir / "scenes");
  const std::string missing = w.episodes.back().scene_id;
  ASSERT_NE(missing, w.episodes.front().scene_id);
  fs::remove(run.dir / "scenes" / (missing + ".glb"));
  auto vln = oracleGraphConfig();
  vln.scenes_dir = run.dir / "scenes";
  vln.subset.limit = 0;  // every scene, the missing one too
  vln.vis_episodes = 0;
  const auto s = runs::runVlnEvaluation(vln, run.dir / "vln" / "partial_graph");
  ASSERT_GT(s.num_failed, 0);
  ASSERT_GT(s.metrics.num_episodes, 0);
  run.report();
  const std::string said = std::to_string(s.num_failed) + " of " +
                           std::to_string(s.num_failed + s.metrics.num_episodes) +
                           " episodes failed and are left out";
  const std::string html = core::readFile(run.dir / "report.html");
  EXPECT_NE(rowOf(html, "partial_graph").find(said), std::string::npos)
      << rowOf(html, "partial_graph");
  EXPECT_EQ(rowOf(html, "oracle_graph").find("failed"), std::string::npos);
  EXPECT_NE(core::readFile(run.dir / "report.md").find(said), std::string::npos);
}

TEST(Report, AFolderThatIsNotARunIsAnInputError) {
  ReportConfig c;
  c.run_dir = "/nonexistent/run";
  EXPECT_THROW(writeReport(c), core::InputError);
}

}  // namespace
}  // namespace smartway::report
