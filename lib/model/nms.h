#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// Waypoint extraction from predictor logits (docs/reference.md section 5): softmax over all
// 120 x 12 cells, then up to K greedy picks of the global maximum, each suppressing the cells
// within `row_window` rows (circularly) and `column_window` columns around it. A kept
// waypoint carries its softmax value.
//
// `cwp_compat` reproduces the upstream code on current torch: the map is padded by one row on
// each side, the picked row is index / 12 in true division (so the window shifts when the
// picked column is not 0), the column distance wraps one-sidedly (min(|dx|, |dx + 12|)), and
// picks that land in a padding row are dropped.
#include <vector>

namespace at {
class Tensor;  // torch::Tensor is at::Tensor (a using-declaration in torch)
}
namespace torch {
using at::Tensor;
}
namespace smartway::core {
class ConfigSection;
}

namespace smartway::model {

struct NmsOptions {
  int max_waypoints = 5;    ///< K, [1, 1440]
  int row_window = 5;       ///< suppression half-height, rows (3 deg each), [0, 60]
  int column_window = 7;    ///< suppression half-width, columns (0.25 m each), [0, 12]
  double min_score = 0.0;   ///< drop picks whose softmax value is below this, [0, 1]
  bool cwp_compat = false;  ///< the upstream quirks above

  /// Reads `nms: {max_waypoints, row_window, column_window, min_score, cwp_compat}`.
  static NmsOptions fromConfig(const core::ConfigSection& section);
};

struct Waypoint {
  int row = 0, column = 0;
  float score = 0.f;         ///< softmax probability of the cell
  double bearing_rad = 0.0;  ///< clockwise from forward
  double distance_m = 0.0;   ///< (column + 1) * 0.25
};

/// logits [120, 12] (any float dtype, CPU) -> waypoints in pick order.
std::vector<Waypoint> extractWaypoints(const torch::Tensor& logits, const NmsOptions& options = {});
/// The NMS map: softmax values at the kept cells, 0 elsewhere; [120, 12] float.
torch::Tensor nmsMap(const torch::Tensor& logits, const NmsOptions& options = {});

}  // namespace smartway::model
