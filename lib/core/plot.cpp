#include "core/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace smartway::core {

ImageU8 linePlot(const std::vector<PlotSeries>& series, const std::string& title,
                 const std::string& x_label, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 40, bottom = 50;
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
  auto px = [&](double x) {
    return left + static_cast<int>((x - x0) / (x1 - x0) * (width - left - right));
  };
  auto py = [&](double y) {
    return height - bottom - static_cast<int>((y - y0) / (y1 - y0) * (height - top - bottom));
  };
  const cv::Scalar axis(60, 60, 60);
  cv::rectangle(img, {left, top}, {width - right, height - bottom}, axis, 1);
  for (int k = 0; k <= 4; ++k) {
    const double y = y0 + (y1 - y0) * k / 4;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", y);
    cv::putText(img, buf, {5, py(y) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1, cv::LINE_AA);
    const double x = x0 + (x1 - x0) * k / 4;
    std::snprintf(buf, sizeof buf, "%.3g", x);
    cv::putText(img, buf, {px(x) - 10, height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis,
                1, cv::LINE_AA);
  }
  cv::putText(img, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, x_label, {width / 2 - 20, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1,
              cv::LINE_AA);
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
    cv::line(img, {width - right - 150, top + 15 + 18 * static_cast<int>(s)},
             {width - right - 125, top + 15 + 18 * static_cast<int>(s)}, c, 2);
    cv::putText(img, series[s].label, {width - right - 120, top + 19 + 18 * static_cast<int>(s)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  ImageU8 out(width, height, 3);
  std::copy(rgb.data, rgb.data + out.data.size(), out.data.begin());
  return out;
}

}  // namespace smartway::core
