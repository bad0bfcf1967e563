#include "train/evaluation.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <random>

#include "core/config.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "data/dataset_builder.h"
#include "model/weights.h"
#include "data/waypoint_store.h"
#include "fixture.h"
#include "model/checkpoint.h"
#include "model/nms.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace {
namespace fs = std::filesystem;
using core::Vec3;

struct RandomSample {
  data::WaypointSample stored;
  std::vector<float> logits;
};

// Random viewpoints as the issue asks: 1-6 neighbours, several stacked in one row (nearer ones
// before and after farther ones), rows at the 0/360 seam, distances under 0.25 and past 3.25 m.
std::vector<RandomSample> randomSamples(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<float> normal(0.f, 1.f);
  std::vector<RandomSample> out;
  for (int i = 0; i < n; ++i) {
    RandomSample r;
    auto& s = r.stored;
    s.position = {float(u(rng) * 2 - 1), float(u(rng) * 0.2), float(u(rng) * 2 - 1)};
    s.yaw = float(u(rng) * 2 * core::kPi - core::kPi);
    for (int c = 0; c < core::kCells; ++c) {
      r.logits.push_back(normal(rng) * 2.f);
      s.target[c] = u(rng) < 0.2 ? float(u(rng) * 10) : 0.f;
      s.obstacle[c] = u(rng) < 0.3;
      s.occupancy[c] = u(rng) < 0.7;
    }
    if (u(rng) < 0.3) {  // two peaks in one row, 9 columns apart: NMS keeps both (7-column window)
      const int row = int(u(rng) * 120);
      r.logits[core::cellIndex(row, 0)] = 9.f;
      r.logits[core::cellIndex(row, 9 + int(u(rng) * 3))] = 8.5f;
    }
    const int count = 1 + int(u(rng) * 6);
    std::vector<int> rows;
    for (int k = 0; k < count; ++k) {
      int row;
      if (!rows.empty() && u(rng) < 0.4)
        row = rows[size_t(u(rng) * rows.size())];  // stacked
      else if (u(rng) < 0.3)
        row = std::vector<int>{119, 0, 1}[size_t(u(rng) * 3)];  // the seam
      else
        row = int(u(rng) * 120);
      rows.push_back(row);
      const double bearing = core::degToRad(3.0 * row + (u(rng) * 2.4 - 1.2));  // inside the row
      const double dist = 0.1 + u(rng) * 3.9;
      s.neighbours.push_back(s.position + core::directionOfBearing(s.yaw, bearing) * float(dist));
    }
    out.push_back(std::move(r));
  }
  return out;
}

nlohmann::json toJson(const std::vector<RandomSample>& samples) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : samples) {
    const auto& s = r.stored;
    nlohmann::json n = nlohmann::json::array();
    for (const auto& p : s.neighbours) n.push_back({p.x, p.y, p.z});
    list.push_back({{"logits", r.logits},
                    {"target", std::vector<float>(s.target.begin(), s.target.end())},
                    {"obstacle", std::vector<int>(s.obstacle.begin(), s.obstacle.end())},
                    {"occupancy", std::vector<int>(s.occupancy.begin(), s.occupancy.end())},
                    {"source", {s.position.x, s.position.y, s.position.z}},
                    {"yaw", s.yaw},
                    {"neighbours", n}});
  }
  return {{"samples", list}};
}

TEST(Evaluation, BothProtocolsMatchThePythonReferencePerSampleAndAveraged) {
  smartway::testing::TempDir dir;
  const auto samples = randomSamples(200, 15);
  core::writeJsonAtomic(dir / "in.json", toJson(samples));
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " tests/train/wz_eval_reference.py " +
      (dir / "in.json").string() + " " + (dir / "out.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto ref = core::readJson(dir / "out.json");
  int stacked_rows_with_two_kept_cells = 0, wz_lists_shorter = 0;
  for (const auto protocol : {EvalProtocol::kCwpCompat, EvalProtocol::kDefault}) {
    const bool compat = protocol == EvalProtocol::kCwpCompat;
    const auto& expected = ref.at(protocolName(protocol));
    eval::WaypointMetricsAccumulator acc(compat);
    double wayscore = 0, chamfer = 0;
    int distance_samples = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      auto e = evalSampleOf(samples[i].stored, protocol);
      const auto logits = torch::tensor(samples[i].logits).reshape({120, 12});
      const auto map =
          model::nmsMap(logits, protocolNms(model::NmsOptions{}, protocol)).contiguous();
      std::copy(map.data_ptr<float>(), map.data_ptr<float>() + core::kCells, e.nms.begin());
      if (compat) {
        wz_lists_shorter += e.neighbours.size() < samples[i].stored.neighbours.size();
        int kept = 0;
        for (float v : e.nms) kept += v > 0;
        stacked_rows_with_two_kept_cells += kept > static_cast<int>(eval::candidates(e.nms).size());
      }
      const auto got = eval::evaluateSample(e, compat);
      const auto& want = expected.at(i);
      const std::string where =
          std::string(protocolName(protocol)) + " sample " + std::to_string(i);
      ASSERT_EQ(got.candidates, want.at("candidates").get<int>()) << where;
      EXPECT_EQ(got.open, want.at("open").get<int>()) << where;
      EXPECT_EQ(got.open_occ, want.at("open_occ").get<int>()) << where;
      EXPECT_NEAR(got.wayscore, want.at("wayscore").get<double>(), 1e-6) << where;
      EXPECT_EQ(got.delta, want.at("delta").get<double>()) << where;
      ASSERT_EQ(got.has_distances, want.at("has_distances").get<bool>()) << where;
      EXPECT_NEAR(got.chamfer, want.at("chamfer").get<double>(), 1e-6) << where;
      EXPECT_NEAR(got.hausdorff, want.at("hausdorff").get<double>(), 1e-6) << where;
      EXPECT_NEAR(got.pred_distance, want.at("pred_distance").get<double>(), 1e-6) << where;
      acc.add(got);
      wayscore += want.at("wayscore").get<double>();
      if (want.at("has_distances").get<bool>()) {
        chamfer += want.at("chamfer").get<double>();
        ++distance_samples;
      }
    }
    const auto m = acc.result();
    EXPECT_NEAR(m.wayscore, wayscore / samples.size(), 1e-6);  // the mean over samples
    EXPECT_NEAR(m.chamfer, chamfer / distance_samples, 1e-6);
  }
  // The inputs exercise what differs between the protocols.
  EXPECT_GT(stacked_rows_with_two_kept_cells, 5);
  EXPECT_GT(wz_lists_shorter, 20);
}

TEST(Evaluation, CwpGroundTruthListDropsANearerNeighbourListedAfterAFartherOne) {
  data::WaypointSample s;
  s.yaw = 0;
  const Vec3 far{0.f, 0.f, -2.f}, near{0.f, 0.f, -1.f}, beyond{0.f, 0.f, -4.f},
      right{1.5f, 0.f, 0.f};
  s.neighbours = {far, near, right,
                  beyond};  // near after far: WZ skips it; beyond is farther: kept
  const auto wz = evalSampleOf(s, EvalProtocol::kCwpCompat).neighbours;
  ASSERT_EQ(wz.size(), 3u);
  EXPECT_EQ(wz[0], far);
  EXPECT_EQ(wz[1], right);
  EXPECT_EQ(wz[2], beyond);
  EXPECT_EQ(evalSampleOf(s).neighbours.size(), 4u);  // the default keeps every neighbour
  s.neighbours = {near, far};                        // nearer first: both in WZ's list
  EXPECT_EQ(evalSampleOf(s, EvalProtocol::kCwpCompat).neighbours.size(), 2u);
}

TEST(Evaluation, ProtocolOverridesTheModelsNms) {
  model::NmsOptions nms;
  nms.cwp_compat = true;
  nms.max_waypoints = 3;
  EXPECT_FALSE(protocolNms(nms, EvalProtocol::kDefault).cwp_compat);
  EXPECT_TRUE(protocolNms(model::NmsOptions{}, EvalProtocol::kCwpCompat).cwp_compat);
  EXPECT_EQ(protocolNms(nms, EvalProtocol::kDefault).max_waypoints, 3);
}

TEST(Evaluation, RunWritesTheProtocolAndTheBaselines) {
  smartway::testing::TempDir dir;
  WaypointEvalRequest request;
  request.data = fixture::dataDir() / "val_unseen.h5";
  request.protocol = EvalProtocol::kCwpCompat;
  request.vis = 1;
  const auto rows = evaluateWaypointRun(request, dir.path());
  ASSERT_EQ(rows.size(), 2u);  // no checkpoint: the two baselines
  EXPECT_EQ(core::readJson(dir / "baselines.json").at("protocol"), "cwp_compat");
  EXPECT_NE(waypointTable(rows).find("baseline: uniform prior"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "table.md"));
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));  // only a model writes it
}

// A checkpoint trained on the fixture's rig, evaluated on data of the TurtleBot rig: refused by
// input_adapter exact, adapted (and recorded) by resize.
TEST(Evaluation, AnotherRigFollowsTheCheckpointsInputAdapterAndIsRecorded) {
  smartway::testing::TempDir dir;
  const auto cfg = core::Config::fromString(
      "camera: {include: " +
      (smartway::testing::projectRoot() / "configs/camera/turtlebot4_oakd_pro.yaml").string() +
      "}\nhouse: {min_rooms: 3, max_rooms: 3}\nprocedural: {val_unseen: {count: 1, seed: 500}}\n"
      "val_seen_fraction: 0\ngraph: {max_viewpoints: 6}\nvis_samples: 0\n");
  data::buildWaypointDataset(data::DatasetConfig::fromConfig(cfg.root()), dir / "turtle", 2);
  auto m = model::buildSeededModel(fixture::modelConfig(), 3);
  model::Checkpoint c{fixture::modelYaml(),
                      1,
                      model::stateDict(*m->predictor()),
                      {},
                      model::encoderWeightsHash(*m),
                      "{}",
                      0,
                      3,
                      data::WaypointReader(fixture::dataDir() / "train.h5").rig().toJson()};
  model::saveCheckpoint(dir / "c.pt", c);
  c.model_yaml += "\ninput_adapter: exact\n";
  model::saveCheckpoint(dir / "exact.pt", c);
  WaypointEvalRequest request;
  request.checkpoint = dir / "exact.pt";
  request.data = dir / "turtle/val_unseen.h5";
  request.cache_dir = dir / "cache";
  request.vis = 0;
  try {
    evaluateWaypointRun(request, dir / "refused");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("turtlebot4_oakd_pro"), std::string::npos) << e.what();
  }
  request.checkpoint = dir / "c.pt";
  const auto rows = evaluateWaypointRun(request, dir / "eval");
  EXPECT_GT(rows.at(0).metrics.num_samples, 0);
  const auto rig = core::readJson(dir / "eval/metrics.json").at("camera_rig");
  EXPECT_TRUE(rig.at("changed").get<bool>());
  EXPECT_TRUE(rig.at("resized").get<bool>());
  EXPECT_EQ(rig.at("evaluation").at("name"), "turtlebot4_oakd_pro");
  EXPECT_EQ(rig.at("training").at("depth").at("height"), 256);
}

}  // namespace
}  // namespace smartway::train
