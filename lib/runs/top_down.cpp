#include "runs/top_down.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace smartway::runs {
using nav::Episode;
using nav::EpisodeResult;
using nav::SceneAssets;

namespace {
// OpenCV draws in BGR order; the image is handed back as RGB.
const cv::Scalar green(60, 170, 40), blue(220, 90, 30), red(40, 40, 220), orange(0, 150, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.34;
constexpr int kMarkW = 14, kGap = 8;  // a key entry: its mark, a space, its word, a gap

// The marks the map and its key share.
void drawPathSegment(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour) {
  cv::line(img, a, b, colour, 2, cv::LINE_AA);
}
void drawCollision(cv::Mat& img, cv::Point p, const cv::Scalar& colour) {
  cv::drawMarker(img, p, colour, cv::MARKER_TILTED_CROSS, 6, 1);
}
void drawCandidate(cv::Mat& img, cv::Point p, const cv::Scalar& colour) {
  cv::circle(img, p, 2, colour, -1, cv::LINE_AA);
}

enum class Mark { kLine, kCross, kDot, kRing };
struct KeyEntry {
  Mark mark;
  cv::Scalar colour;
  const char* word;
};
// The map's marks in the order they are drawn, so the picture explains itself.
const KeyEntry kKey[] = {{Mark::kLine, green, "reference"},
                         {Mark::kLine, blue, "agent"},
                         {Mark::kCross, red, "collision"},
                         {Mark::kDot, orange, "candidate"},
                         {Mark::kRing, red, "goal radius"}};

int keyWidth() {
  int x = 4;
  for (const auto& e : kKey) x += kMarkW + 3 + core::textWidth(e.word, kFontScale) + kGap;
  return x;
}

// The key on the footer line that starts at row `top`.
void drawKey(cv::Mat& canvas, int top) {
  const int mid = top + 9;
  int x = 4;
  for (const auto& e : kKey) {
    const cv::Point c(x + kMarkW / 2, mid);
    switch (e.mark) {
      case Mark::kLine: drawPathSegment(canvas, {x, mid}, {x + kMarkW, mid}, e.colour); break;
      case Mark::kCross: drawCollision(canvas, c, e.colour); break;
      case Mark::kDot: drawCandidate(canvas, c, e.colour); break;
      case Mark::kRing:
        cv::circle(canvas, c, 5, e.colour, 1);  // aliased: a 1 px ring keeps its colour
        break;
    }
    x += kMarkW + 3;
    cv::putText(canvas, e.word, {x, mid + 4}, kFont, kFontScale, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    x += core::textWidth(e.word, kFontScale) + kGap;
  }
}
}  // namespace

core::ImageU8 topDownMap(const SceneAssets& scene, const Episode& episode,
                         const EpisodeResult& result, double success_radius, double mpp) {
  auto bounds = scene.navmesh->bounds();
  for (const auto& p : result.path) bounds.extend(p);
  bounds.extend(episode.goal);
  const float margin = static_cast<float>(success_radius) * 0.5f + 0.5f;
  const float x0 = bounds.min.x - margin, z0 = bounds.min.z - margin;
  const int w = std::clamp(static_cast<int>((bounds.max.x + margin - x0) / mpp), 16, 4000);
  const int h = std::clamp(static_cast<int>((bounds.max.z + margin - z0) / mpp), 16, 4000);
  const int band = 18;  // a header line for the label, and a footer line for the colour key
  const std::string label = episode.id + (result.metrics.success ? ": success" : ": failure") +
                            ", NE " + std::to_string(result.metrics.ne).substr(0, 4) + " m";
  // The canvas is wide enough for the label and the key, so a small scene keeps both whole.
  const int canvas_w = std::max({w, core::textWidth(label, kFontScale) + 8, keyWidth()});
  cv::Mat canvas(h + 2 * band, canvas_w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat img = canvas(cv::Rect(0, band, w, h));
  img.setTo(cv::Scalar(60, 60, 60));
  // Walkable cells: a cell whose centre snaps onto the navmesh within half a cell.
  const float y = (bounds.min.y + bounds.max.y) / 2;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const core::Vec3 p{x0 + (c + 0.5f) * static_cast<float>(mpp), y,
                         z0 + (r + 0.5f) * static_cast<float>(mpp)};
      const auto s = scene.navmesh->snap(p);
      if (s && (*s - p).horizontalNorm() < 0.5 * mpp)
        img.at<cv::Vec3b>(r, c) = cv::Vec3b(225, 225, 225);
    }
  auto px = [&](const core::Vec3& p) {
    return cv::Point(static_cast<int>((p.x - x0) / mpp), static_cast<int>((p.z - z0) / mpp));
  };
  const auto radius_px = [&](double m) { return std::max(1, static_cast<int>(m / mpp)); };
  for (const auto& o : scene.objects)
    cv::rectangle(img, px(o.min), px(o.max), cv::Scalar(150, 120, 90), 1);
  for (size_t i = 1; i < episode.reference_path.size(); ++i)
    drawPathSegment(img, px(episode.reference_path[i - 1]), px(episode.reference_path[i]), green);
  for (const auto& p : episode.reference_path) cv::circle(img, px(p), 3, green, -1, cv::LINE_AA);
  for (const auto& s : result.steps)
    for (const auto& c : s.candidates) drawCandidate(img, px(c.position), orange);
  for (size_t i = 1; i < result.path.size(); ++i)
    drawPathSegment(img, px(result.path[i - 1]), px(result.path[i]), blue);
  for (size_t i = 0; i < result.path_collided.size() && i < result.path.size(); ++i)
    if (result.path_collided[i]) drawCollision(img, px(result.path[i]), red);
  cv::circle(img, px(episode.start_position), 5, green, -1, cv::LINE_AA);
  cv::circle(img, px(episode.goal), 5, red, -1, cv::LINE_AA);
  cv::circle(img, px(episode.goal), radius_px(success_radius), red, 1, cv::LINE_AA);
  cv::putText(canvas, label, {4, 13}, kFont, kFontScale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  drawKey(canvas, h + band);
  core::ImageU8 out(canvas.cols, canvas.rows, 3);
  for (int r = 0; r < canvas.rows; ++r)
    for (int c = 0; c < canvas.cols; ++c) {
      const auto& v = canvas.at<cv::Vec3b>(r, c);
      out.at(c, r, 0) = v[2];
      out.at(c, r, 1) = v[1];
      out.at(c, r, 2) = v[0];
    }
  return out;
}

}  // namespace smartway::runs
