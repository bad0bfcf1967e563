#include "runs/top_down.h"

#include <gtest/gtest.h>

#include <array>

#include "nav/fixture.h"

namespace smartway::runs {
namespace {
using Rgb = std::array<uint8_t, 3>;

// The map's colours as RGB (top_down.cpp draws them in OpenCV's BGR).
constexpr Rgb kGreen{40, 170, 60}, kBlue{30, 90, 220}, kRed{220, 40, 40}, kOrange{255, 150, 0};

bool isColour(const core::ImageU8& img, int c, int r, const Rgb& colour) {
  return img.at(c, r, 0) == colour[0] && img.at(c, r, 1) == colour[1] &&
         img.at(c, r, 2) == colour[2];
}

// Pixels of exactly `colour` in rows [r0, r1).
int countColour(const core::ImageU8& img, const Rgb& colour, int r0, int r1) {
  int n = 0;
  for (int r = r0; r < r1; ++r)
    for (int c = 0; c < img.width; ++c) n += isColour(img, c, r, colour);
  return n;
}

struct Drawn {
  std::shared_ptr<const nav::SceneAssets> scene;
  nav::Episode episode;
  nav::EpisodeResult result;
};

// The fixture's first episode, walked along its reference path with one collision and one
// step's candidates.
Drawn firstEpisodeWalked() {
  const auto& world = nav::fixture::world();
  Drawn d;
  d.episode = world.episodes.front();
  nav::SceneCacheOptions so;
  so.scenes_dir = world.scenes();
  d.scene = nav::loadSceneAssets(d.episode.scene_id, so);
  d.result.path = d.episode.reference_path;
  d.result.path_collided.assign(d.result.path.size(), false);
  d.result.path_collided.back() = true;
  nav::StepRecord step;
  nav::Candidate c;
  c.position = d.episode.start_position + core::Vec3{1, 0, 0};
  step.candidates = {c};
  d.result.steps = {step};
  d.result.metrics.success = true;
  d.result.metrics.ne = 1.25;
  return d;
}

TEST(TopDown, TheKeyNamesEveryColourOnItsOwnLine) {
  const auto d = firstEpisodeWalked();
  const double mpp = 0.05;
  const auto img = runs::topDownMap(*d.scene, d.episode, d.result, 3.0, mpp);
  const int footer = img.height - 18;
  for (const auto& colour : {kGreen, kBlue, kRed, kOrange}) {
    EXPECT_GT(countColour(img, colour, 18, footer), 0) << "on the map: " << int(colour[0]);
    EXPECT_GT(countColour(img, colour, footer, img.height), 0) << "in the key: " << int(colour[0]);
  }
  // The header and the key take a line each; the map keeps its scale between them.
  auto bounds = d.scene->navmesh->bounds();
  const double span_x = bounds.max.x - bounds.min.x;
  EXPECT_GE(img.width, static_cast<int>(span_x / mpp));
}

TEST(TopDown, ASmallMapKeepsTheWholeKey) {
  const auto d = firstEpisodeWalked();
  // At 1 m a pixel the map is a few pixels wide: the canvas widens for the label and the key,
  // so the key's last entry (the goal radius, red) is still drawn.
  const auto big = runs::topDownMap(*d.scene, d.episode, d.result, 3.0, 0.05);
  const auto small = runs::topDownMap(*d.scene, d.episode, d.result, 3.0, 1.0);
  EXPECT_LT(small.height, big.height);
  const int footer = small.height - 18;
  int rightmost_red = -1;
  for (int r = footer; r < small.height; ++r)
    for (int c = 0; c < small.width; ++c)
      if (isColour(small, c, r, kRed)) rightmost_red = std::max(rightmost_red, c);
  EXPECT_GT(rightmost_red, small.width / 2);  // the ring, right of the collision cross
  EXPECT_EQ(countColour(small, kBlue, footer, small.height),
            countColour(big, kBlue, big.height - 18, big.height));
}

}  // namespace
}  // namespace smartway::runs
