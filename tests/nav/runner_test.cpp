#include "nav/runner.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <chrono>
#include <future>

#include "core/config.h"
#include "core/cpu_budget.h"
#include "core/errors.h"
#include "fixture.h"
#include "model/panorama_predictor.h"
#include "model/waypoint_model.h"
#include "nav/navigator_registry.h"

namespace smartway::nav {
namespace {

// What a test navigator that looks at images and history declares.
NavigatorNeeds imagesAndHistory(CandidateImages images) {
  NavigatorNeeds needs;
  needs.images = images;
  needs.history = true;
  return needs;
}

RunnerConfig graphConfig() {
  RunnerConfig c;
  c.candidates = CandidateSource::kGraph;
  c.max_navigator_steps = 10;
  return c;
}

std::shared_ptr<const SceneAssets> sceneOf(const Episode& e) {
  SceneCacheOptions so;
  so.scenes_dir = fixture::world().scenes();
  return loadSceneAssets(e.scene_id, so);
}

TEST(Runner, OracleOnGraphCandidatesReachesTheGoalAndRandomDoesWorse) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  eval::VlnMetricsAccumulator oracle_acc, random_acc;
  for (const auto& e : w.episodes) {
    const auto scene = cache.get(e.scene_id);
    auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
    const auto r = runEpisode(e, *scene, nullptr, *oracle, graphConfig());
    oracle_acc.add(r.metrics);
    EXPECT_EQ(r.path.front(), *scene->navmesh->snap(e.start_position));
    int sub_steps = 0;
    for (const auto& s : r.steps) sub_steps += s.sub_steps;
    EXPECT_EQ(static_cast<int>(r.path.size()), 1 + sub_steps);  // every 0.25 m sub-step is recorded
    double tl = 0;
    for (size_t i = 1; i < r.path.size(); ++i) tl += (r.path[i] - r.path[i - 1]).norm();
    EXPECT_NEAR(r.metrics.tl, tl, 1e-4);  // float steps summed here, double in the metric
    auto random = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kRandom, 3));
    random_acc.add(runEpisode(e, *scene, nullptr, *random, graphConfig()).metrics);
  }
  const auto oracle = oracle_acc.result(), random = random_acc.result();
  EXPECT_GE(oracle.sr, 75.0);  // the graph's neighbours lead to the goal
  EXPECT_GT(oracle.sr, random.sr);
  EXPECT_LT(oracle.ne, random.ne);
}

TEST(Runner, PredictedCandidatesRunThePredictorOncePerStep) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  const auto cfg =
      core::Config::fromString("rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n");
  torch::manual_seed(0);
  const model::WaypointModel model(model::WaypointModelConfig::fromConfig(cfg.root()));
  RunnerConfig c;
  c.rig.rgb = {32, 32, 90};  // depth stays 256 x 256, as the DD-PPO encoder needs
  c.max_navigator_steps = 3;
  auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
  const model::PanoramaPredictor predictor(model);
  const auto r = runEpisode(e, *scene, &predictor, *oracle, c);
  ASSERT_FALSE(r.steps.empty());
  for (const auto& s : r.steps) {
    EXPECT_EQ(s.candidates.size(), 5u);  // K = 5 NMS picks
    EXPECT_GT(s.encode_s, 0.0);
    EXPECT_GT(s.predict_s, 0.0);
    EXPECT_GT(s.render_s, 0.0);
    for (const auto& cand : s.candidates) {
      EXPECT_GE(cand.distance_m, 0.25);
      EXPECT_LE(std::abs(cand.bearing_rad), core::kPi + 1e-9);
    }
  }
  EXPECT_LE(r.steps.size(), 3u);
}

TEST(Runner, RobotProtocolOnTheTurtlebotRigResizesForTheEncoders) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  const auto cfg =
      core::Config::fromString("rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n");
  const model::WaypointModel model(model::WaypointModelConfig::fromConfig(cfg.root()));
  const auto root = core::Config::fromString(
      "camera: {include: " +
      (smartway::testing::projectRoot() / "configs/camera/turtlebot4_oakd_pro.yaml").string() +
      "}\nvln: {protocol: robot, max_navigator_steps: 2}\n");
  RunnerConfig c = RunnerConfig::fromConfig(root.root().section("vln"), root.root());
  EXPECT_EQ(c.success_radius, 2.0);  // the real-world threshold
  EXPECT_EQ(c.rig.camera_height_m, 0.70);
  auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
  const model::PanoramaPredictor predictor(model);
  const auto r =
      runEpisode(e, *scene, &predictor, *oracle, c);  // input_adapter resize, the default
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps[0].candidates.size(), 5u);
  // input_adapter exact: 256 x 160 depth straight into the encoder, a shape error.
  const auto exact_cfg = core::Config::fromString(
      "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\ninput_adapter: exact\n");
  const model::WaypointModel exact(model::WaypointModelConfig::fromConfig(exact_cfg.root()));
  const model::PanoramaPredictor exact_predictor(exact);
  EXPECT_ANY_THROW(runEpisode(e, *scene, &exact_predictor, *oracle, c));
}

TEST(Runner, NavigatorsSeeTheInstructionHistoryAndImages) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  struct Recorder : Navigator {
    Recorder() : Navigator(imagesAndHistory(CandidateImages::kFacing)) {}
    std::string name() const override { return "recorder"; }
    std::vector<Observation> seen;
    Decision decide(const Observation& o) override {
      seen.push_back(o);
      return {Decision::Kind::kMove, 0, -1};
    }
  } recorder;
  RunnerConfig c;
  c.candidates = CandidateSource::kUniform;  // always 5 candidates
  c.rig.rgb = {48, 48, 90};
  c.max_navigator_steps = 3;
  const auto r = runEpisode(e, *scene, nullptr, recorder, c);
  ASSERT_EQ(recorder.seen.size(), 3u);
  for (size_t k = 0; k < recorder.seen.size(); ++k) {
    const auto& o = recorder.seen[k];
    EXPECT_EQ(o.instruction, e.instruction);
    EXPECT_EQ(o.history.size(), k);
    if (k > 0) {
      EXPECT_EQ(o.history.back().reached, o.position);
    }
    for (const auto& cand : o.candidates) {
      EXPECT_EQ(cand.image.width, 48);
      EXPECT_EQ(cand.image.channels, 3);
    }
  }
  for (const auto& s : r.steps)
    for (const auto& cand : s.candidates)
      EXPECT_TRUE(cand.image.empty());  // records keep no pictures
}

TEST(Runner, ProtocolsJudgeSuccessTheirWay) {
  // An episode the oracle solves.
  const Episode* found = nullptr;
  for (const auto& ep : fixture::world().episodes) {
    auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
    if (!found && runEpisode(ep, *sceneOf(ep), nullptr, *oracle, graphConfig()).metrics.success)
      found = &ep;
  }
  ASSERT_NE(found, nullptr);
  const Episode& e = *found;
  const auto scene = sceneOf(e);
  // A navigator that never stops: opennav counts the final position, vlnce needs STOP.
  struct Walker : Navigator {
    std::string name() const override { return "walker"; }
    const sim::NavMesh* nav = nullptr;
    core::Vec3 goal;
    void beginEpisode(const Episode& ep, const SceneAssets& s, double) override {
      nav = s.navmesh.get();
      goal = ep.goal;
    }
    Decision decide(const Observation& o) override {
      int best = 0;
      double bd = 1e9;
      for (size_t i = 0; i < o.candidates.size(); ++i) {
        const double d = nav->geodesicDistance(*nav->snap(o.candidates[i].position), goal);
        if (d < bd) {
          bd = d;
          best = static_cast<int>(i);
        }
      }
      return {Decision::Kind::kMove, best};
    }
  } walker;
  // The oracle's moves without its STOP: the walker chooses as the oracle does.
  auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
  const auto stopped = runEpisode(e, *scene, nullptr, *oracle, graphConfig());
  ASSERT_TRUE(stopped.stop_called && stopped.metrics.success);
  auto c = graphConfig();
  c.max_navigator_steps = static_cast<int>(stopped.steps.size()) - 1;
  const auto open = runEpisode(e, *scene, nullptr, walker, c);
  EXPECT_FALSE(open.stop_called);
  EXPECT_EQ(open.path.back(), stopped.path.back());
  // Env steps: each move one and STOP one; the walker's budget ran out without a STOP.
  EXPECT_EQ(stopped.metrics.steps_taken, static_cast<int>(stopped.steps.size()));
  EXPECT_EQ(open.metrics.steps_taken, c.max_navigator_steps);
  c.protocol = Protocol::kVlnce;
  c.max_actions = 500;
  const auto vlnce = runEpisode(e, *scene, nullptr, walker, c);
  EXPECT_FALSE(vlnce.stop_called);
  EXPECT_FALSE(vlnce.metrics.success);
  EXPECT_LE(vlnce.actions, 500);
  EXPECT_EQ(vlnce.metrics.steps_taken, vlnce.actions);  // every low-level action an env step
  EXPECT_GT(vlnce.actions, static_cast<int>(vlnce.steps.size()));
  EXPECT_TRUE(open.metrics.success) << "NE " << open.metrics.ne;
}

TEST(Runner, UntrainedBaselinesGiveCandidatesFromThePanorama) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  for (const auto source : {CandidateSource::kUniform, CandidateSource::kFreeSpace}) {
    RunnerConfig c;
    c.candidates = source;
    c.max_navigator_steps = 2;
    auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
    const auto r = runEpisode(e, *scene, nullptr, *oracle, c);
    ASSERT_FALSE(r.steps.empty()) << candidateSourceName(source);
    EXPECT_EQ(r.steps[0].candidates.size(), 5u) << candidateSourceName(source);
    EXPECT_GT(r.steps[0].render_s, 0.0);
  }
}

TEST(Runner, RendersWaitForTheirCoresInTheSharedBudgetAndChangeNothing) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  RunnerConfig c;
  c.candidates = CandidateSource::kFreeSpace;
  c.max_navigator_steps = 3;
  auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
  const auto alone = runEpisode(e, *scene, nullptr, *oracle, c);
  core::CpuBudget cpu(1);
  c.cpu_budget = &cpu;
  auto held = cpu.acquire(1);  // another worker's render
  auto shared = std::async(std::launch::async, [&] {
    auto navigator = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
    return runEpisode(e, *scene, nullptr, *navigator, c);
  });
  EXPECT_EQ(shared.wait_for(std::chrono::milliseconds(300)), std::future_status::timeout);
  EXPECT_EQ(cpu.waiting(), 1);
  held = core::CpuBudget::Lease();
  const auto r = shared.get();
  ASSERT_EQ(r.path.size(), alone.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(r.path[i], alone.path[i]) << i;
  EXPECT_EQ(cpu.freeCores(), 1);
}

TEST(Runner, StartOffTheNavmeshIsAnInputError) {
  auto e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  e.start_position = {1000.f, 0.f, 1000.f};
  auto oracle = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kOracle, 0));
  const auto message = [&] {
    try {
      runEpisode(e, *scene, nullptr, *oracle, graphConfig());
    } catch (const core::InputError& error) {
      return std::string(error.what());
    }
    return std::string("not refused");
  };
  EXPECT_EQ(message(), "the start position (1000.00, 0.00, 1000.00) is off the navmesh of " +
                           e.scene_id + " (no walkable point near it)");
  // Beyond the navmesh's west edge: within the snap extents, but too far to stand on.
  const auto b = scene->navmesh->bounds();
  for (float z = b.min.z; z <= b.max.z; z += 0.1f) {
    const core::Vec3 p{b.min.x - 0.7f, b.min.y, z};
    if (const auto s = scene->navmesh->snap(p); s && (*s - p).horizontalNorm() > 0.5f) {
      e.start_position = p;
      break;
    }
  }
  ASSERT_LT(e.start_position.x, b.min.x);
  EXPECT_NE(message().find("(its nearest walkable point is 0."), std::string::npos) << message();
}

}  // namespace
}  // namespace smartway::nav

namespace smartway::nav {
namespace {
// The smartway protocol (base_il_trainer.py): no STOP before the third decision (a STOP then is
// upstream's index 0, the first clockwise candidate), STOP ends the episode after, success
// needs it; the blind reverse walks the last move back; nearest-view images are panorama views.
TEST(Runner, SmartwayProtocolRules) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  struct Script : Navigator {
    Script() : Navigator(imagesAndHistory(CandidateImages::kNearestView)) {}
    std::string name() const override { return "script"; }
    std::vector<Observation> seen;
    std::vector<Decision> plan;
    Decision decide(const Observation& o) override {
      seen.push_back(o);
      return plan.at(seen.size() - 1);
    }
  } script;
  script.plan = {{Decision::Kind::kStop, -1, -1},
                 {Decision::Kind::kReverse, -1, -1},
                 {Decision::Kind::kStop, -1, -1}};
  const auto cfg = core::Config::fromString(
      "vln: {protocol: smartway, candidates: uniform}\ncamera: {rgb: {width: 32, height: 32}}\n");
  RunnerConfig c = RunnerConfig::fromConfig(cfg.root().section("vln"), cfg.root());
  EXPECT_EQ(c.max_navigator_steps, 20);
  EXPECT_EQ(c.stop_from_step, 2);
  EXPECT_EQ(c.dtw, eval::DtwMethod::kFastdtw);
  const auto r = runEpisode(e, *scene, nullptr, script, c);
  ASSERT_EQ(script.seen.size(), 3u);
  EXPECT_FALSE(script.seen[0].stop_allowed);
  EXPECT_FALSE(script.seen[1].stop_allowed);
  EXPECT_TRUE(script.seen[2].stop_allowed);
  // Step 0's STOP became a move to the first candidate clockwise.
  ASSERT_EQ(r.steps[0].decision.kind, Decision::Kind::kMove);
  double first = 1e9;
  for (const auto& cand : r.steps[0].candidates)
    first = std::min(first, clockwiseDegrees(cand.bearing_rad));
  const auto& moved = r.steps[0].candidates[static_cast<size_t>(r.steps[0].decision.candidate)];
  EXPECT_NEAR(clockwiseDegrees(moved.bearing_rad), first, 1e-6);
  // Step 1 reversed it: back near the start (sliding may shorten either leg), facing back.
  ASSERT_EQ(r.steps[1].decision.kind, Decision::Kind::kReverse);
  EXPECT_LT((script.seen[2].position - script.seen[0].position).horizontalNorm(), 0.3f);
  EXPECT_TRUE(script.seen[2].history.back().backtrack);
  EXPECT_TRUE(r.stop_called);
  EXPECT_EQ(r.metrics.steps_taken, 3);  // a move, a reverse, STOP: one env step each
  ASSERT_EQ(r.move_ends.size(), 2u);
  EXPECT_EQ(r.path_distance.size(), r.path.size());
  // Images: candidate k's picture is the panorama view nearest its bearing.
  const auto pano = scene->renderer->renderPanorama(script.seen[0].position, script.seen[0].yaw,
                                                    c.rig, true, false);
  for (const auto& cand : script.seen[0].candidates)
    EXPECT_EQ(cand.image.data,
              pano.rgb.at(static_cast<size_t>(nearestView(cand.bearing_rad))).data);
}

TEST(Runner, NearestViewRoundsHalfWayClockwise) {
  // Policy_ViewSelection_VLNBERT.py: (row + 5) // 10, 12 -> 0, for every heatmap row.
  for (int row = 0; row < 120; ++row)
    EXPECT_EQ(nearestView(core::degToRad(3.0 * row)), ((row + 5) / 10) % 12) << row;
  EXPECT_EQ(nearestView(core::degToRad(-15.0)), 0);
  EXPECT_EQ(nearestView(core::degToRad(-16.0)), 11);
}
}  // namespace
}  // namespace smartway::nav
