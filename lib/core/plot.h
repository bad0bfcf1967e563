#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Minimal line plots (OpenCV drawing) for run folders: loss curves and the like.
#include <string>
#include <vector>

#include "core/image.h"

namespace smartway::core {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

/// A width x height RGB image with axes, grid lines at round values, the series in distinct
/// colours and a legend right of the frame (it never covers a curve; the frame narrows for it).
ImageU8 linePlot(const std::vector<PlotSeries>& series, const std::string& title,
                 const std::string& x_label, int width = 720, int height = 420);

/// Axis ticks for [lo, hi]: the multiples of one step of 1, 2 or 5 x 10^k that lie in it, the
/// smallest such step that gives at most `max_ticks` of them (taken as at least 5, which makes
/// at least two ticks). Whole epochs get whole ticks. {lo} for an empty or non-finite range.
std::vector<double> niceTicks(double lo, double hi, int max_ticks = 6);

}  // namespace smartway::core
