#include "eval/vln_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/json_io.h"
#include "testing/support.h"

namespace smartway::eval {
namespace {
using core::Vec3;

Vec3 vec(const nlohmann::json& j) { return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()}; }

TEST(VlnMetrics, StraightRunToTheGoal) {
  VlnEpisodeInput in;
  for (int i = 0; i <= 8; ++i) in.path.push_back({0.f, 0.f, -0.5f * i}), in.distance_to_goal.push_back(5.0 - 0.5 * i);
  in.reference = in.path;
  in.start_distance = 5.0;
  in.stop_called = true;
  in.forward_steps = 16, in.collided_steps = 4;
  const auto m = vlnEpisodeMetrics(in, SuccessRule::kStopInside);
  EXPECT_NEAR(m.tl, 4.0, 1e-6);
  EXPECT_NEAR(m.ne, 1.0, 1e-12);
  EXPECT_TRUE(m.success && m.oracle_success);
  EXPECT_NEAR(m.spl, 1.0, 1e-12);          // d0 = 5 >= TL = 4
  EXPECT_NEAR(m.ndtw, 1.0, 1e-12);         // the reference itself
  EXPECT_NEAR(m.collision_rate, 0.25, 1e-12);
  in.stop_called = false;  // vlnce needs STOP; opennav judges the final position
  EXPECT_FALSE(vlnEpisodeMetrics(in, SuccessRule::kStopInside).success);
  EXPECT_TRUE(vlnEpisodeMetrics(in, SuccessRule::kFinalInside).success);
  EXPECT_EQ(vlnEpisodeMetrics(in, SuccessRule::kStopInside).sdtw, 0.0);
  EXPECT_THROW(vlnEpisodeMetrics(VlnEpisodeInput{}, SuccessRule::kStopInside), std::logic_error);
}

TEST(VlnMetrics, DtwIsExact) {
  // A path that lingers: DTW matches each point to its nearest in order.
  const std::vector<Vec3> a{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, b{{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 1}};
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
    for (const auto& p : gt.at(std::to_string(e.at("episode_id").get<int>())).at("locations")) base.reference.push_back(vec(p));
    base.start_distance = e.at("info").at("geodesic_distance").get<double>();
    for (int variant = 0; variant < 4; ++variant) {
      VlnEpisodeInput in = base;
      for (const auto& p : e.at("reference_path")) in.path.push_back(vec(p));
      if (variant == 3) in.path = base.reference;  // dense, as an agent's sub-steps are: FastDTW approximates
      if (variant > 0) {  // jitter every point; the second variant also stops early
        for (auto& p : in.path) p = p + Vec3{noise(rng), 0.f, noise(rng)};
        if (variant == 2) in.path.resize(std::max<size_t>(1, in.path.size() / 2));
        if (variant == 3) std::reverse(in.path.begin() + static_cast<long>(in.path.size() / 3), in.path.end());
      }
      for (const auto& p : in.path) in.distance_to_goal.push_back((goal - p).norm());
      in.stop_called = u(rng) < 0.7;
      in.forward_steps = 10 + int(u(rng) * 40), in.collided_steps = int(u(rng) * 10);
      inputs.push_back(in);
    }
  }
  for (const auto rule : {SuccessRule::kStopInside, SuccessRule::kFinalInside}) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& in : inputs) {
      nlohmann::json path = nlohmann::json::array(), ref = nlohmann::json::array();
      for (const auto& p : in.path) path.push_back({p.x, p.y, p.z});
      for (const auto& p : in.reference) ref.push_back({p.x, p.y, p.z});
      list.push_back({{"path", path}, {"distance_to_goal", in.distance_to_goal}, {"reference", ref},
                      {"start_distance", in.start_distance}, {"success_radius", in.success_radius},
                      {"stop_called", in.stop_called}, {"forward_steps", in.forward_steps},
                      {"collided_steps", in.collided_steps}});
    }
    smartway::testing::TempDir dir;
    core::writeJsonAtomic(dir / "in.json",
                          {{"episodes", list}, {"rule", rule == SuccessRule::kStopInside ? "stop_inside" : "final_inside"}});
    const auto r = smartway::testing::runCommand(smartway::testing::python() + " tests/eval/vln_metrics_reference.py " +
                                                 (dir / "in.json").string() + " " + (dir / "out.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto ref = core::readJson(dir / "out.json");
    int successes = 0, fast_differs = 0;
    VlnMetricsAccumulator acc;
    for (size_t i = 0; i < inputs.size(); ++i) {
      const auto m = vlnEpisodeMetrics(inputs[i], rule);
      const auto& w = ref.at(i);
      EXPECT_NEAR(m.tl, w.at("tl").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.ne, w.at("ne").get<double>(), 1e-6) << i;
      EXPECT_EQ(m.oracle_success, w.at("oracle_success").get<bool>()) << i;
      EXPECT_EQ(m.success, w.at("success").get<bool>()) << i;
      EXPECT_NEAR(m.spl, w.at("spl").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.ndtw, w.at("ndtw").get<double>(), 1e-6) << i;
      if (rule == SuccessRule::kStopInside) {  // FastDTW once is enough (it does not depend on the rule)
        auto fast = inputs[i];
        fast.dtw = DtwMethod::kFast;
        const auto f = vlnEpisodeMetrics(fast, rule);
        EXPECT_NEAR(f.ndtw, w.at("ndtw_fast").get<double>(), 1e-6) << i;
        EXPECT_LE(f.ndtw, m.ndtw + 1e-12) << i;  // an approximation never beats the exact DTW
        fast_differs += std::abs(f.ndtw - m.ndtw) > 1e-9;
      }
      EXPECT_NEAR(m.sdtw, w.at("sdtw").get<double>(), 1e-6) << i;
      EXPECT_NEAR(m.collision_rate, w.at("collision_rate").get<double>(), 1e-12) << i;
      successes += m.success;
      acc.add(m);
    }
    if (rule == SuccessRule::kStopInside) EXPECT_GT(fast_differs, 0);  // the approximation shows on real paths
    EXPECT_GT(successes, 20);  // both outcomes occur
    EXPECT_LT(successes, static_cast<int>(inputs.size()));
    EXPECT_EQ(acc.result().num_episodes, static_cast<int64_t>(inputs.size()));
    EXPECT_NEAR(acc.result().sr, 100.0 * successes / inputs.size(), 1e-9);
  }
}

}  // namespace
}  // namespace smartway::eval
