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

/// A width x height RGB image with axes, the series in distinct colours and a legend.
ImageU8 linePlot(const std::vector<PlotSeries>& series, const std::string& title,
                 const std::string& x_label, int width = 720, int height = 420);

}  // namespace smartway::core
