#include "core/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace smartway::core {
namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.4, kLegendScale = 0.45;

std::string tickLabel(double v, double step) {
  // Enough decimals for the step (0.25 -> 2), none for whole steps. niceTicks gives +0, not -0.
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
}  // namespace

std::vector<double> niceTicks(double lo, double hi, int max_ticks) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  // With 5 or more, the first step that fits is at most 2.5x one that gave 6+ ticks: 2+ ticks.
  max_ticks = std::max(max_ticks, 5);
  // The step is m * 10^e; below 1 a tick is (k m) / 10^-e, so 0.6 prints as 0.6, not 0.6000...1.
  for (int e = static_cast<int>(std::floor(std::log10((hi - lo) / max_ticks)));; ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double scale = std::pow(10.0, std::abs(e));
      const double step = e >= 0 ? m * scale : m / scale;
      const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
      if (last - first + 1 > max_ticks) continue;
      std::vector<double> ticks;
      for (double k = first; k <= last; ++k)
        ticks.push_back((e >= 0 ? k * m * scale : k * m / scale) + 0.0);  // + 0.0: no -0
      return ticks;
    }
}

ImageU8 linePlot(const std::vector<PlotSeries>& series, const std::string& title,
                 const std::string& x_label, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (x0 > x1) {
    x0 = 0;
    x1 = 1;
    y0 = 0;
    y1 = 1;
  }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  const auto x_ticks = niceTicks(x0, x1), y_ticks = niceTicks(y0, y1);
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1;

  // The frame leaves room for the widest y label on the left and the legend on the right.
  int left = 20;
  for (double y : y_ticks) left = std::max(left, textWidth(tickLabel(y, y_step), kTickScale) + 12);
  int legend_w = 0;
  for (const auto& s : series) legend_w = std::max(legend_w, textWidth(s.label, kLegendScale));
  const int right = series.empty() ? 20 : legend_w + 45, top = 40, bottom = 50;
  const int frame_right = std::max(left + 20, width - right);
  auto px = [&](double x) {
    return left + static_cast<int>((x - x0) / (x1 - x0) * (frame_right - left));
  };
  auto py = [&](double y) {
    return height - bottom - static_cast<int>((y - y0) / (y1 - y0) * (height - top - bottom));
  };
  const cv::Scalar axis(60, 60, 60), grid(225, 225, 225);
  for (double y : y_ticks) {
    cv::line(img, {left, py(y)}, {frame_right, py(y)}, grid, 1);
    const auto label = tickLabel(y, y_step);
    cv::putText(img, label, {left - 6 - textWidth(label, kTickScale), py(y) + 4}, kFont, kTickScale,
                axis, 1, cv::LINE_AA);
  }
  for (double x : x_ticks) {
    cv::line(img, {px(x), top}, {px(x), height - bottom}, grid, 1);
    const auto label = tickLabel(x, x_step);
    cv::putText(img, label, {px(x) - textWidth(label, kTickScale) / 2, height - bottom + 18}, kFont,
                kTickScale, axis, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {frame_right, height - bottom}, axis, 1);
  cv::putText(img, title, {left, 25}, kFont, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, x_label, {(left + frame_right - textWidth(x_label, 0.45)) / 2, height - 12},
              kFont, 0.45, axis, 1, cv::LINE_AA);
  static const cv::Scalar colours[] = {
      {200, 80, 30}, {30, 120, 220}, {40, 170, 60}, {160, 40, 160}, {20, 20, 20}};
  for (size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar c = colours[s % 5];
    for (size_t i = 1; i < series[s].x.size() && i < series[s].y.size(); ++i)
      if (std::isfinite(series[s].y[i - 1]) && std::isfinite(series[s].y[i]))
        cv::line(img, {px(series[s].x[i - 1]), py(series[s].y[i - 1])},
                 {px(series[s].x[i]), py(series[s].y[i])}, c, 2, cv::LINE_AA);
    if (series[s].x.size() == 1)
      cv::circle(img, {px(series[s].x[0]), py(series[s].y[0])}, 3, c, -1);
    const int row = top + 15 + 18 * static_cast<int>(s);
    cv::line(img, {frame_right + 10, row}, {frame_right + 35, row}, c, 2);
    cv::putText(img, series[s].label, {frame_right + 40, row + 4}, kFont, kLegendScale,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  ImageU8 out(width, height, 3);
  std::copy(rgb.data, rgb.data + out.data.size(), out.data.begin());
  return out;
}

}  // namespace smartway::core
