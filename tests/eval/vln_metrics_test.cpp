#include "eval/vln_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/json_io.h"
#include "testing/support.h"

namespace smartway::eval {
namespace {
using core::Vec3;

Vec3 vec(const nlohmann::json& j) {
  return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()};
}

// The three rule families of nav/runner.h.
MetricRules vlnceRules() { return {true, false, false, true, DtwMethod::kExact}; }
MetricRules opennavRules() { return {false, true, false, false, DtwMethod::kExact}; }
MetricRules smartwayRules() { return {true, true, true, false, DtwMethod::kExact}; }

nlohmann::json pointsJson(const std::vector<Vec3>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : v) out.push_back({p.x, p.y, p.z});
  return out;
}

TEST(VlnMetrics, StraightRunToTheGoal) {
  VlnEpisodeInput in;
  for (int i = 0; i <= 8; ++i) {
    in.path.push_back({0.f, 0.f, -0.5f * i});
    in.distance_to_goal.push_back(5.0 - 0.5 * i);
  }
  in.reference = in.path;
  in.start_distance = 5.0;
  in.stop_called = true;
  in.forward_steps = 16;
  in.collided_steps = 4;
  const auto m = vlnEpisodeMetrics(in, vlnceRules());
  EXPECT_NEAR(m.tl, 4.0, 1e-6);
  EXPECT_NEAR(m.ne, 1.0, 1e-12);
  EXPECT_TRUE(m.success && m.oracle_success);
  EXPECT_NEAR(m.spl, 1.0, 1e-12);   // d0 = 5 >= TL = 4
  EXPECT_NEAR(m.ndtw, 1.0, 1e-12);  // the reference itself
  EXPECT_NEAR(m.collision_rate, 0.25, 1e-12);
  in.stop_called = false;  // vlnce needs STOP; opennav judges the final position
  EXPECT_FALSE(vlnEpisodeMetrics(in, vlnceRules()).success);
  EXPECT_FALSE(vlnEpisodeMetrics(in, smartwayRules()).success);  // smartway: STOP and <= 3
  EXPECT_TRUE(vlnEpisodeMetrics(in, opennavRules()).success);
  EXPECT_EQ(vlnEpisodeMetrics(in, vlnceRules()).sdtw, 0.0);
  EXPECT_THROW(vlnEpisodeMetrics(VlnEpisodeInput{}, vlnceRules()), std::logic_error);
}

// habitat's StepsTaken: one per env.step, STOP included; VLN-CE steps by low-level actions,
// SmartWay by whole moves.
TEST(VlnMetrics, StepsTakenCountsTheEnvStepsOfEachProtocol) {
  EXPECT_EQ(stepsTaken(Protocol::kVlnce, 37, 4, true), 37);
  EXPECT_EQ(stepsTaken(Protocol::kVlnce, 36, 4, false), 36);
  for (const auto protocol : {Protocol::kSmartway, Protocol::kRobot, Protocol::kOpenNav}) {
    EXPECT_EQ(stepsTaken(protocol, 37, 4, true), 5) << protocolName(protocol);
    EXPECT_EQ(stepsTaken(protocol, 180, 20, false), 20) << protocolName(protocol);
    EXPECT_EQ(stepsTaken(protocol, 0, 0, false), 0) << protocolName(protocol);
  }
  VlnEpisodeInput in;
  in.path = {{0.f, 0.f, 0.f}, {0.f, 0.f, -0.25f}};
  in.distance_to_goal = {5.0, 4.75};
  in.reference = in.path;
  in.steps_taken = 2;
  VlnMetricsAccumulator acc;
  acc.add(vlnEpisodeMetrics(in, smartwayRules()));
  EXPECT_EQ(vlnEpisodeMetrics(in, smartwayRules()).steps_taken, 2);
  in.steps_taken = 7;
  acc.add(vlnEpisodeMetrics(in, smartwayRules()));
  EXPECT_DOUBLE_EQ(acc.result().steps_taken, 4.5);  // a mean over episodes, as upstream's
}

// The rules that differ between families: `<` or `<=`, which points count for OSR, repeats in nDTW.
TEST(VlnMetrics, RuleSetsDifferWhereUpstreamDoes) {
  VlnEpisodeInput in;
  // Start 5 m away, pass exactly 3.0 m at a sub-step inside a move, end at 4 m after STOP.
  const std::vector<double> d{5.0, 4.0, 3.0, 3.5, 4.0, 4.0};
  for (size_t i = 0; i < d.size(); ++i) {
    in.path.push_back({0.f, 0.f, -0.25f * std::min<size_t>(i, 4)});
    in.distance_to_goal.push_back(d[i]);
  }
  in.move_ends = {3, 5};  // two moves: sub-steps 1..3, then 4..5 (the last one blocked)
  in.reference = {{0, 0, 0}, {0, 0, -0.5f}};  // the repeated end point costs 0.5 m more
  in.start_distance = 5.0;
  in.stop_called = true;
  EXPECT_FALSE(vlnEpisodeMetrics(in, vlnceRules()).oracle_success);     // 3.0 is not < 3
  EXPECT_TRUE(vlnEpisodeMetrics(in, opennavRules()).oracle_success);    // every position, <=
  EXPECT_FALSE(vlnEpisodeMetrics(in, smartwayRules()).oracle_success);  // only the move ends count
  in.move_ends = {2, 5};
  EXPECT_TRUE(vlnEpisodeMetrics(in, smartwayRules()).oracle_success);
  in.distance_to_goal.back() = 3.0;
  EXPECT_TRUE(vlnEpisodeMetrics(in, smartwayRules()).success);
  EXPECT_FALSE(vlnEpisodeMetrics(in, vlnceRules()).success);
  // The blocked last sub-step repeats a position: VLN-CE's nDTW drops it, SmartWay's keeps it.
  EXPECT_GT(vlnEpisodeMetrics(in, vlnceRules()).ndtw, vlnEpisodeMetrics(in, smartwayRules()).ndtw);
  in.move_ends = {9};
  EXPECT_THROW(vlnEpisodeMetrics(in, smartwayRules()), std::logic_error);
}

// fastdtw both ways, against the transcriptions of the package's two files: distance and warping
// path identical on random paths shaped like VLN ones (0.25 m steps, lingering, blocked repeats),
// and the two implementations disagree on some of them (ties).
TEST(VlnMetrics, FastdtwMatchesBothUpstreamImplementations) {
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<int> length(1, 60), move(0, 3);
  std::vector<std::pair<std::vector<Vec3>, std::vector<Vec3>>> pairs;
  auto walk = [&](int n) {
    std::vector<Vec3> p{{0.f, 0.f, 0.f}};
    const Vec3 steps[] = {
        {0.25f, 0.f, 0.f}, {0.f, 0.f, -0.25f}, {0.f, 0.f, 0.f}, {-0.25f, 0.f, 0.f}};
    for (int i = 1; i < n; ++i) p.push_back(p.back() + steps[move(rng)]);
    return p;
  };
  for (int k = 0; k < 300; ++k) pairs.push_back({walk(length(rng)), walk(length(rng))});
  nlohmann::json in = nlohmann::json::array();
  for (const auto& [a, b] : pairs) in.push_back({{"a", pointsJson(a)}, {"b", pointsJson(b)}});
  smartway::testing::TempDir dir;
  core::writeJsonAtomic(dir / "in.json", in);
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " tests/eval/fastdtw_reference.py " +
      (dir / "in.json").string() + " " + (dir / "out.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto want = core::readJson(dir / "out.json");
  int differ = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    for (const auto& [method, key] :
         {std::pair{DtwMethod::kFastdtw, "cy"}, std::pair{DtwMethod::kFastdtwPy, "py"}}) {
      const auto got = fastDtw(pairs[k].first, pairs[k].second, method);
      EXPECT_NEAR(got.distance, want[k][key][0].get<double>(), 1e-9) << k << " " << key;
      std::vector<std::pair<int, int>> path;
      for (const auto& c : want[k][key][1]) path.push_back({c[0].get<int>(), c[1].get<int>()});
      EXPECT_EQ(got.path, path) << k << " " << key;
      EXPECT_GE(got.distance, dtwDistance(pairs[k].first, pairs[k].second) - 1e-9);
    }
    differ += want[k]["cy"] != want[k]["py"];
  }
  EXPECT_GT(differ, 0);  // the tie order shows
  EXPECT_EQ(core::enumFromName(kDtwMethodNames, "fastdtw"), DtwMethod::kFastdtw);
  EXPECT_EQ(core::enumFromName(kDtwMethodNames, "fast"), std::nullopt);
}

TEST(VlnMetrics, DtwIsExact) {
  // A path that lingers: DTW matches each point to its nearest in order.
  const std::vector<Vec3> a{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}},
      b{{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 1}};
  EXPECT_NEAR(dtwDistance(a, b), 1.0, 1e-12);
  EXPECT_NEAR(dtwDistance(a, a), 0.0, 1e-12);
}

// The reference paths of the shared R2R-CE episodes, and perturbed copies of them, against the
// numpy reference: every metric equal to 1e-6. Geodesic distances are inputs to these pure
// functions; without the MP3D meshes the test uses the Euclidean distance to the goal.
TEST(VlnMetrics, MatchThePythonReferenceOnTheSharedEpisodes) {
  SMARTWAY_REQUIRE_SHARED(episodes_file, "r2r_ce/val_unseen/OpenNav_R2R-CE_100_bertidx.json.gz");
  SMARTWAY_REQUIRE_SHARED(gt_file, "r2r_ce/val_unseen/val_unseen_gt.json.gz");
  const auto episodes = core::readJson(episodes_file).at("episodes");
  const auto gt = core::readJson(gt_file);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> noise(0.f, 0.6f);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<VlnEpisodeInput> inputs;
  for (const auto& e : episodes) {
    const Vec3 goal = vec(e.at("goals").at(0).at("position"));
    VlnEpisodeInput base;
    for (const auto& p : gt.at(std::to_string(e.at("episode_id").get<int>())).at("locations"))
      base.reference.push_back(vec(p));
    base.start_distance = e.at("info").at("geodesic_distance").get<double>();
    for (int variant = 0; variant < 4; ++variant) {
      VlnEpisodeInput in = base;
      for (const auto& p : e.at("reference_path")) in.path.push_back(vec(p));
      if (variant == 3)
        in.path = base.reference;  // dense, as an agent's sub-steps are: FastDTW approximates
      if (variant > 0) {           // jitter every point; the second variant also stops early
        for (auto& p : in.path) p = p + Vec3{noise(rng), 0.f, noise(rng)};
        if (variant == 2) in.path.resize(std::max<size_t>(1, in.path.size() / 2));
        if (variant == 3)
          std::reverse(in.path.begin() + static_cast<long>(in.path.size() / 3), in.path.end());
      }
      for (const auto& p : in.path) in.distance_to_goal.push_back((goal - p).norm());
      in.stop_called = u(rng) < 0.7;
      in.forward_steps = 10 + int(u(rng) * 40);
      in.collided_steps = int(u(rng) * 10);
      for (int k = 1; k < static_cast<int>(in.path.size()); k += 1 + int(u(rng) * 4))
        in.move_ends.push_back(k);
      in.move_ends.push_back(static_cast<int>(in.path.size()) - 1);
      inputs.push_back(in);
    }
  }
  for (const auto& rules : {vlnceRules(), opennavRules(), smartwayRules()}) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& in : inputs) {
      nlohmann::json path = nlohmann::json::array(), ref = nlohmann::json::array();
      for (const auto& p : in.path) path.push_back({p.x, p.y, p.z});
      for (const auto& p : in.reference) ref.push_back({p.x, p.y, p.z});
      list.push_back({{"path", path},
                      {"distance_to_goal", in.distance_to_goal},
                      {"reference", ref},
                      {"start_distance", in.start_distance},
                      {"success_radius", in.success_radius},
                      {"stop_called", in.stop_called},
                      {"forward_steps", in.forward_steps},
                      {"collided_steps", in.collided_steps},
                      {"move_ends", in.move_ends}});
    }
    smartway::testing::TempDir dir;
    core::writeJsonAtomic(dir / "in.json", {{"episodes", list},
                                            {"rules",
                                             {{"success_needs_stop", rules.success_needs_stop},
                                              {"inclusive", rules.inclusive},
                                              {"endpoints_only", rules.endpoints_only},
                                              {"dtw_drop_repeats", rules.dtw_drop_repeats}}}});
    const auto r = smartway::testing::runCommand(
        smartway::testing::python() + " tests/eval/vln_metrics_reference.py " +
        (dir / "in.json").string() + " " + (dir / "out.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto ref = core::readJson(dir / "out.json");
    int successes = 0, fast_differs = 0;
    VlnMetricsAccumulator acc;
    for (size_t i = 0; i < inputs.size(); ++i) {
      const auto m = vlnEpisodeMetrics(inputs[i], rules);
      const auto& w = ref.at(i);
      EXPECT_NEAR(m.tl, w.at("tl").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.ne, w.at("ne").get<double>(), 1e-6) << i;
      EXPECT_EQ(m.oracle_success, w.at("oracle_success").get<bool>()) << i;
      EXPECT_EQ(m.success, w.at("success").get<bool>()) << i;
      EXPECT_NEAR(m.spl, w.at("spl").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.ndtw, w.at("ndtw").get<double>(), 1e-6) << i;
      for (const auto& [method, key] : {std::pair{DtwMethod::kFastdtw, "ndtw_fastdtw"},
                                        std::pair{DtwMethod::kFastdtwPy, "ndtw_fastdtw_py"}}) {
        auto fast_rules = rules;
        fast_rules.dtw = method;
        const auto f = vlnEpisodeMetrics(inputs[i], fast_rules);
        EXPECT_NEAR(f.ndtw, w.at(key).get<double>(), 1e-6) << i;
        EXPECT_LE(f.ndtw, m.ndtw + 1e-12) << i;  // an approximation never beats the exact DTW
        fast_differs += std::abs(f.ndtw - m.ndtw) > 1e-9;
      }
      EXPECT_NEAR(m.sdtw, w.at("sdtw").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.collision_rate, w.at("collision_rate").get<double>(), 1e-12) << i;
      successes += m.success;
      acc.add(m);
    }
    EXPECT_GT(fast_differs, 0);  // the approximation shows on real paths
    EXPECT_GT(successes, 20);    // both outcomes occur
    EXPECT_LT(successes, static_cast<int>(inputs.size()));
    EXPECT_EQ(acc.result().num_episodes, static_cast<int64_t>(inputs.size()));
    EXPECT_NEAR(acc.result().sr, 100.0 * successes / inputs.size(), 1e-9);
  }
}

// The count of the selection: the failed ones and the ones the metrics are over.
TEST(VlnMetrics, FailedEpisodesTextCountsTheWholeSelection) {
  EXPECT_EQ(failedEpisodesText(3, 97), "3 of 100 episodes failed and are left out");
}

}  // namespace
}  // namespace smartway::eval
