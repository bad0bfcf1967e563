#include "nav/navigator.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "nav/navigator_registry.h"
#include "nav/runner.h"
#include "nav/tagger.h"

namespace smartway::nav {
namespace {

TEST(Navigator, InstructionLandmarksAndTurns) {
  EXPECT_EQ(
      instructionLandmarks(
          "Walk out of the bedroom and turn left. Go past the sofa and stop next to the fridge "
          "in the kitchen."),
      (std::vector<std::string>{"sofa", "fridge"}));
  EXPECT_EQ(instructionLandmarks("Pass the two chairs, then the wall and the floor lamp."),
            (std::vector<std::string>{"chair", "lamp"}));  // plural, structure left out
  EXPECT_EQ(instructionFirstTurn("Leave the kitchen and turn slight right. Then left."), "right");
  EXPECT_EQ(instructionFirstTurn("Go ahead."), "");
}

TEST(Navigator, RandomIsSeededByTheEpisode) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  Observation o;
  for (int i = 0; i < 6; ++i) o.candidates.push_back({});
  auto a = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kRandom, 5)),
       b = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kRandom, 5));
  const auto& e = w.episodes.front();
  a->beginEpisode(e, *cache.get(e.scene_id), 3.0);
  b->beginEpisode(w.episodes.back(), *cache.get(w.episodes.back().scene_id), 3.0);
  b->beginEpisode(e, *cache.get(e.scene_id), 3.0);  // the same episode again: the same choices
  for (int k = 0; k < 10; ++k) EXPECT_EQ(a->decide(o).candidate, b->decide(o).candidate);
}

TEST(Navigator, LandmarkFollowsTheInstructionBetterThanRandom) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  const auto tagger = makeTagger(NavigatorConfig::ofType(NavigatorType::kLandmark).tagger);
  RunnerConfig c;
  c.candidates = CandidateSource::kGraph;
  c.max_navigator_steps = 8;
  c.tagger = tagger.get();
  eval::VlnMetricsAccumulator landmark, random;
  int tagged = 0;
  for (const auto& e : w.episodes) {
    const auto scene = cache.get(e.scene_id);
    auto l = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kLandmark, 0));
    const auto r = runEpisode(e, *scene, nullptr, *l, c);
    for (const auto& s : r.steps)
      for (const auto& cand : s.candidates) tagged += !cand.tags.empty();
    landmark.add(r.metrics);
    for (uint64_t seed = 0; seed < 5; ++seed) {  // random's mean over seeds
      auto n = offlineNavigators().make(NavigatorConfig::ofType(NavigatorType::kRandom, seed));
      random.add(runEpisode(e, *scene, nullptr, *n, c).metrics);
    }
  }
  EXPECT_GT(tagged, 0);  // the runner tagged the candidates for it
  std::cout << "landmark SR " << landmark.result().sr << " NE " << landmark.result().ne
            << " | random SR " << random.result().sr << " NE " << random.result().ne << "\n";
  EXPECT_LT(landmark.result().ne, random.result().ne);
}

}  // namespace
}  // namespace smartway::nav
