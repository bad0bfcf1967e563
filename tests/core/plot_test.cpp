#include "core/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace smartway::core {
namespace {

TEST(Plot, TicksAreRoundMultiplesInsideTheRange) {
  EXPECT_EQ(niceTicks(1, 24), (std::vector<double>{5, 10, 15, 20}));  // whole epochs
  EXPECT_EQ(niceTicks(-2.5, 32.2), (std::vector<double>{0, 10, 20, 30}));
  EXPECT_EQ(niceTicks(0, 1), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(niceTicks(3, 3), (std::vector<double>{3}));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> centre(-1e3, 1e3), log_span(-4, 4);
  for (int trial = 0; trial < 2000; ++trial) {
    const double lo = centre(rng), hi = lo + std::pow(10.0, log_span(rng));
    const auto ticks = niceTicks(lo, hi);
    ASSERT_GE(ticks.size(), 2u) << lo << " " << hi;
    ASSERT_LE(ticks.size(), 6u) << lo << " " << hi;
    const double step = ticks[1] - ticks[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                std::abs(mantissa - 5) < 1e-6)
        << step;
    for (double t : ticks) {
      EXPECT_GE(t, lo - step * 1e-6);
      EXPECT_LE(t, hi + step * 1e-6);
    }
  }
}

// Pixels of black text (anti-aliased: darker than the axis grey, 60) in the box.
int textPixelsIn(const ImageU8& img, int c0, int c1, int r0, int r1) {
  int n = 0;
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c)
      n += img.at(c, r, 0) < 40 && img.at(c, r, 1) < 40 && img.at(c, r, 2) < 40;
  return n;
}

TEST(Plot, TheLegendStaysOutsideTheFrameAndInsideTheImage) {
  // A curve along the top right, where a legend inside the frame would cover it, and the label
  // the loss plot once cut at the edge.
  PlotSeries flat{"train occupancy BCE", {1, 2, 3, 4}, {5, 5, 5, 5}};
  PlotSeries rising{"val", {1, 2, 3, 4}, {1, 2, 3, 5}};
  const int w = 720, h = 420;
  const auto img = linePlot({flat, rising}, "loss", "epoch", w, h);
  ASSERT_EQ(img.width, w);
  // The frame's right edge: the axis grey on the middle row, scanning from the right.
  int frame_right = -1;
  for (int c = w - 1; c >= 0 && frame_right < 0; --c)
    if (img.at(c, h / 2, 0) == 60 && img.at(c, h / 2, 1) == 60 && img.at(c, h / 2, 2) == 60)
      frame_right = c;
  ASSERT_GT(frame_right, w / 2);
  // The legend's black text lies right of the frame, and the frame holds none (tick labels and
  // the title are outside it too).
  EXPECT_GT(textPixelsIn(img, frame_right + 1, w, 40, h - 50), 0);
  EXPECT_EQ(textPixelsIn(img, 0, frame_right, 41, h - 51), 0);
  // The long label is not cut at the image's edge.
  EXPECT_EQ(textPixelsIn(img, w - 3, w, 0, h), 0);
}

}  // namespace
}  // namespace smartway::core
