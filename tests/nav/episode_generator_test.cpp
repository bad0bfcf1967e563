#include "nav/episode_generator.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "fixture.h"

namespace smartway::nav {
namespace {
using core::Vec3;

TEST(EpisodeGenerator, TurnWordsFollowTheAngle) {
  EXPECT_EQ(turnWord(0.0), "straight");
  EXPECT_EQ(turnWord(core::degToRad(35)), "slight right");
  EXPECT_EQ(turnWord(core::degToRad(-90)), "left");
  EXPECT_EQ(turnWord(core::degToRad(130)), "sharp right");
  EXPECT_EQ(turnWord(core::degToRad(175)), "around");
  // A path north (-Z), then east (+X): a right turn; then north again: a left turn.
  const std::vector<Vec3> path{{0, 0, 0}, {0, 0, -2}, {2, 0, -2}, {2, 0, -4}};
  EXPECT_NEAR(core::radToDeg(turnAngle(path, 1)), 90.0, 1e-4);
  EXPECT_NEAR(core::radToDeg(turnAngle(path, 2)), -90.0, 1e-4);
}

TEST(EpisodeGenerator, EpisodesAreR2RLike) {
  const auto& w = fixture::world();
  ASSERT_GE(w.episodes.size(), 4u);
  const auto config = fixture::generatorConfig();
  for (const auto& e : w.episodes) {
    const int edges = static_cast<int>(e.reference_path.size()) - 1;
    EXPECT_GE(edges, config.min_edges) << e.id;
    EXPECT_LE(edges, config.max_edges) << e.id;
    double length = 0;
    for (size_t i = 1; i < e.reference_path.size(); ++i)
      length += (e.reference_path[i] - e.reference_path[i - 1]).norm();
    EXPECT_GE(length, config.min_length_m) << e.id;
    EXPECT_LE(length, config.max_length_m) << e.id;
    EXPECT_EQ(e.goal, e.reference_path.back());
    EXPECT_EQ(e.goal_radius, 3.0);
    ASSERT_GE(e.gt_locations.size(), 2u);
    for (size_t i = 1; i < e.gt_locations.size(); ++i)
      EXPECT_LE((e.gt_locations[i] - e.gt_locations[i - 1]).norm(), 0.2501f) << e.id;
    EXPECT_LT((e.gt_locations.back() - e.goal).norm(), 1e-3f);
    EXPECT_GT(e.geodesic_distance, 0.0);
    EXPECT_FALSE(e.instruction.empty());
  }
}

// Every landmark and room an instruction names is on or beside its reference path, and its turn
// word is the path's first non-straight turn.
TEST(EpisodeGenerator, InstructionsNameOnlyWhatThePathPasses) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  const auto config = fixture::generatorConfig();
  int landmarks = 0, rooms = 0, turns = 0;
  for (const auto& e : w.episodes) {
    const auto scene = cache.get(e.scene_id);
    std::mt19937_64 rng(1);
    InstructionFacts facts;
    const std::string text = describePath(*scene, e.reference_path, config, rng, &facts);
    // Dense points of the path.
    std::vector<Vec3> dense;
    for (size_t i = 1; i < e.reference_path.size(); ++i)
      for (int k = 0; k <= 20; ++k)
        dense.push_back(e.reference_path[i - 1] +
                        (e.reference_path[i] - e.reference_path[i - 1]) * (k / 20.f));
    for (const auto& category : facts.landmarks) {
      ++landmarks;
      std::string word = category;
      EXPECT_NE(text.find(word), std::string::npos) << text;
      bool beside = false;
      for (const auto& o : scene->objects) {
        if (o.category != category) continue;
        for (const auto& p : dense) {
          const double dx = std::max({0.f, o.min.x - p.x, p.x - o.max.x}),
                       dz = std::max({0.f, o.min.z - p.z, p.z - o.max.z});
          const auto* room = scene->roomAt(p);  // seen: from a path point in the object's room
          beside = beside ||
                   (room && room->name == o.room && std::hypot(dx, dz) <= config.landmark_m + 1e-3);
        }
      }
      EXPECT_TRUE(beside) << e.id << ": '" << category << "' is not beside the path: " << text;
    }
    for (const auto& type : facts.rooms) {
      ++rooms;
      bool on = false;
      for (const auto& p : dense) {
        const auto* r = scene->roomAt(p);
        on = on || (r && r->type == type);
      }
      EXPECT_TRUE(on) << e.id << ": room '" << type << "' is not on the path: " << text;
    }
    std::string first_turn;
    for (size_t i = 1; i + 1 < e.reference_path.size() && first_turn.empty(); ++i) {
      const auto word = turnWord(turnAngle(e.reference_path, i));
      if (word != "straight") first_turn = word;
    }
    if (first_turn.empty()) {
      EXPECT_TRUE(facts.turns.empty()) << text;
    } else {
      ++turns;
      ASSERT_EQ(facts.turns.size(), 1u) << text;
      EXPECT_EQ(facts.turns[0], first_turn);
      EXPECT_NE(text.find("turn " + first_turn), std::string::npos) << text;
    }
  }
  EXPECT_GT(landmarks + rooms, 0);
  EXPECT_GT(turns, 0);
}

}  // namespace
}  // namespace smartway::nav
