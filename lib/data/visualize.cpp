#include "data/visualize.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace smartway::data {
using core::PolarGrid;

std::array<uint8_t, 3> heatColour(float v) {
  v = std::clamp(v, 0.f, 1.f);
  const float r = std::min(1.f, 3 * v), g = std::clamp(3 * v - 1, 0.f, 1.f),
              b = std::clamp(3 * v - 2, 0.f, 1.f);
  return {static_cast<uint8_t>(r * 255), static_cast<uint8_t>(g * 255),
          static_cast<uint8_t>(b * 255)};
}

core::ImageU8 sampleOverview(const WaypointSample& s, int cell_px,
                             const std::vector<std::pair<int, int>>& marks) {
  const core::ImageU8 strip = core::hconcat(s.rgb);
  const int views = static_cast<int>(s.rgb.size());
  const int view_w = views ? strip.width / views : 0;
  const int band_h = PolarGrid::kColumns * cell_px;
  core::ImageU8 out(strip.width, strip.height + 3 * (kCaptionPx + band_h), 3);
  std::copy(strip.data.begin(), strip.data.end(), out.data.begin());
  const std::string captions[3] = {
      std::string(kHeatmapCaption) + (marks.empty() ? "" : kMarksCaption), kObstacleCaption,
      kOccupancyCaption};
  for (int band = 0; band < 3; ++band) {
    const int y0 = strip.height + kCaptionPx + band * (kCaptionPx + band_h);
    core::drawText(out, captions[band], 4, y0 - 4, 0.45, {230, 230, 230});
    for (int x = 0; x < out.width; ++x) {
      // Bearing of this pixel column on the strip's axis: view centres at k * 30 deg.
      const double bearing_deg = (static_cast<double>(x) / view_w - 0.5) * 360.0 / views;
      const int row = PolarGrid::rowOfBearingDeg(bearing_deg);
      for (int d = 0; d < PolarGrid::kColumns; ++d) {
        const int c = cellIndex(row, d);
        std::array<uint8_t, 3> colour;
        if (band == 0)
          colour = heatColour(s.target[c] / 10.f);
        else if (band == 1)
          colour = s.obstacle[c] ? std::array<uint8_t, 3>{60, 20, 20}
                                 : std::array<uint8_t, 3>{220, 220, 220};
        else
          colour = s.occupancy[c] ? std::array<uint8_t, 3>{200, 230, 200}
                                  : std::array<uint8_t, 3>{30, 60, 30};
        for (int y = 0; y < cell_px; ++y)
          for (int k = 0; k < 3; ++k) out.at(x, y0 + d * cell_px + y, k) = colour[k];
      }
      // Marks: a box edge in the heatmap band and a tick at the bottom of the views.
      for (const auto& [mr, mc] : marks) {
        if (mr != row || band != 0) continue;
        for (int y = 0; y < cell_px; ++y) {
          const bool edge =
              y == 0 || y == cell_px - 1 ||
              PolarGrid::rowOfBearingDeg((x - 1.0) / view_w * 360.0 / views - 180.0 / views) !=
                  row ||
              PolarGrid::rowOfBearingDeg((x + 1.0) / view_w * 360.0 / views - 180.0 / views) != row;
          if (edge) {
            out.at(x, y0 + mc * cell_px + y, 0) = 0;
            out.at(x, y0 + mc * cell_px + y, 1) = 255;
            out.at(x, y0 + mc * cell_px + y, 2) = 255;
          }
        }
        for (int y = strip.height - 12; y < strip.height; ++y) {
          out.at(x, y, 0) = 0;
          out.at(x, y, 1) = 255;
          out.at(x, y, 2) = 255;
        }
      }
    }
  }
  return out;
}

}  // namespace smartway::data
