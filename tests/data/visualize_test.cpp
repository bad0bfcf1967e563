#include "data/visualize.h"

#include <gtest/gtest.h>

namespace smartway::data {
namespace {
using Rgb = std::array<uint8_t, 3>;

Rgb pixel(const core::ImageU8& img, int x, int y) {
  return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)};
}

// Light caption pixels (the text is light grey on black) in rows [r0, r1).
int captionPixels(const core::ImageU8& img, int r0, int r1) {
  int n = 0;
  for (int r = r0; r < r1; ++r)
    for (int c = 0; c < img.width; ++c) n += img.at(c, r, 0) > 150 && img.at(c, r, 1) > 150;
  return n;
}

// 12 plain grey views, 40 x 30 px; every cell blocked and not free; no target.
WaypointSample greySample() {
  WaypointSample s;
  s.rgb.assign(12, core::ImageU8(40, 30, 3, 128));
  s.obstacle.fill(1);
  s.occupancy.fill(0);
  return s;
}

TEST(Visualize, EachBandSitsUnderItsCaption) {
  const int cell = 6, band = core::PolarGrid::kColumns * cell;
  const auto img = sampleOverview(greySample(), cell);
  ASSERT_EQ(img.width, 12 * 40);
  ASSERT_EQ(img.height, 30 + 3 * (kCaptionPx + band));
  for (int b = 0; b < 3; ++b) {
    const int caption_top = 30 + b * (kCaptionPx + band), band_top = caption_top + kCaptionPx;
    EXPECT_GT(captionPixels(img, caption_top, band_top), 20) << "caption " << b;
    // The band itself: one colour across, what its cells say.
    const Rgb expected = b == 0   ? heatColour(0)
                         : b == 1 ? Rgb{60, 20, 20}   // blocked: dark
                                  : Rgb{30, 60, 30};  // not free: dark green
    for (int y : {band_top, band_top + band - 1})
      for (int x : {0, img.width / 2, img.width - 1}) EXPECT_EQ(pixel(img, x, y), expected);
  }
}

TEST(Visualize, MarksAreCyanInTheHeatmapAndUnderTheViews) {
  const int cell = 6;
  // Row 0 (bearing 0: the middle of view 0), distance column 3.
  const auto img = sampleOverview(greySample(), cell, {{0, 3}});
  const Rgb cyan{0, 255, 255};
  const int heat_top = 30 + kCaptionPx;
  EXPECT_EQ(pixel(img, 20, heat_top + 3 * cell), cyan);  // the box's top edge
  EXPECT_EQ(pixel(img, 20, 29), cyan);                   // the tick at the views' bottom
  EXPECT_NE(pixel(img, 20 + 6 * 40, 29), cyan);          // view 6 has no mark
}

TEST(Visualize, HeatColourRunsFromBlackToWhite) {
  EXPECT_EQ(heatColour(0), (Rgb{0, 0, 0}));
  EXPECT_EQ(heatColour(1), (Rgb{255, 255, 255}));
  EXPECT_EQ(heatColour(2), heatColour(1));  // clamped
  int last = -1;
  for (float v = 0; v <= 1.0f; v += 0.05f) {
    const auto c = heatColour(v);
    const int sum = c[0] + c[1] + c[2];
    EXPECT_GE(sum, last);
    last = sum;
  }
}

}  // namespace
}  // namespace smartway::data
