#include "eval/metrics_json.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace smartway::eval {
namespace {
using nlohmann::json;

std::set<std::string> keysOf(const json& j) {
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.insert(key);
  return keys;
}

// Writes `m`, checks the keys against the file formats' (the header's list), reads it back, and
// checks that each key is required but those `may_be_missing`, which read as a default object's.
template <class Metrics>
void expectMapping(const Metrics& m, const std::set<std::string>& keys,
                   const std::set<std::string>& may_be_missing = {}) {
  const json j = m;
  EXPECT_EQ(keysOf(j), keys);
  EXPECT_EQ(json(j.get<Metrics>()), j);
  for (const auto& key : keys) {
    json missing = j;
    missing.erase(key);
    if (may_be_missing.count(key)) {
      json expected = j;
      expected[key] = json(Metrics{})[key];
      EXPECT_EQ(json(missing.get<Metrics>()), expected) << key;
    } else {
      EXPECT_THROW(missing.get<Metrics>(), json::exception) << key;
    }
  }
}

TEST(MetricsJson, WaypointMetricsKeys) {
  WaypointMetrics m;
  m.open_pct = 87.5;
  m.chamfer = 0.75;
  m.num_samples = 146;
  expectMapping(m, {"num_delta_abs", "num_delta", "open_pct", "open_occ_pct", "wayscore",
                    "pred_distance", "chamfer", "hausdorff", "num_samples"});
  EXPECT_EQ(json(m)["num_samples"], 146);
}

TEST(MetricsJson, VlnEpisodeMetricsKeys) {
  VlnEpisodeMetrics m;
  m.ne = 2.5;
  m.success = true;
  m.collisions = 3;
  m.steps_taken = 7;
  // steps_taken: records written before it was counted lack it (eval_vln counts it again).
  expectMapping(m,
                {"TL", "NE", "oracle_success", "success", "SPL", "nDTW", "SDTW", "collision_rate",
                 "collisions", "steps_taken"},
                {"steps_taken"});
  EXPECT_EQ(json(m)["NE"], 2.5);
  json old = m;
  old.erase("steps_taken");
  EXPECT_EQ(old.get<VlnEpisodeMetrics>().steps_taken, kStepsTakenUnrecorded);
}

TEST(MetricsJson, VlnMetricsKeys) {
  VlnMetrics m;
  m.sr = 37.5;
  m.num_episodes = 40;
  m.steps_taken = 6.5;
  expectMapping(m, {"TL", "NE", "OSR", "SR", "SPL", "nDTW", "SDTW", "collisions", "collision_count",
                    "steps_taken", "num_episodes"});
  EXPECT_EQ(json(m)["SR"], 37.5);
}

TEST(MetricsJson, AWrongTypeThrows) {
  json j = VlnMetrics{};
  j["SR"] = "high";
  EXPECT_THROW(j.get<VlnMetrics>(), json::exception);
}

}  // namespace
}  // namespace smartway::eval
