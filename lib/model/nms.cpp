#include "model/nms.h"

#include <torch/torch.h>

#include <cmath>

#include "core/config.h"
#include "core/polar_grid.h"

namespace smartway::model {

NmsOptions NmsOptions::fromConfig(const core::ConfigSection& n) {
  using core::Bounds;
  NmsOptions o;
  o.max_waypoints = n.getInt("max_waypoints", o.max_waypoints, Bounds::between(1, 1440));
  o.row_window = n.getInt("row_window", o.row_window, Bounds::between(0, 60));
  o.column_window = n.getInt("column_window", o.column_window, Bounds::between(0, 12));
  o.min_score = n.getDouble("min_score", o.min_score, Bounds::between(0, 1));
  o.cwp_compat = n.getBool("cwp_compat", o.cwp_compat);
  return o;
}
using core::PolarGrid;

namespace {
// Picks (row, column, score) on the probability map p [rows][12].
std::vector<Waypoint> pick(const torch::Tensor& logits, const NmsOptions& o) {
  TORCH_CHECK(logits.dim() == 2 && logits.size(0) == PolarGrid::kRows &&
                  logits.size(1) == PolarGrid::kColumns,
              "extractWaypoints expects logits [120, 12], got ", logits.sizes());
  TORCH_CHECK(o.max_waypoints >= 1, "max_waypoints must be >= 1");
  const int rows = PolarGrid::kRows, cols = PolarGrid::kColumns;
  auto prob =
      torch::softmax(logits.to(torch::kDouble).reshape({-1}), 0).reshape({rows, cols}).contiguous();
  std::vector<Waypoint> out;
  if (!o.cwp_compat) {
    std::vector<double> p(prob.data_ptr<double>(), prob.data_ptr<double>() + rows * cols), supp = p;
    for (int k = 0; k < o.max_waypoints; ++k) {
      const int idx = static_cast<int>(std::max_element(supp.begin(), supp.end()) - supp.begin());
      if (supp[idx] <= 0) break;  // everything suppressed
      const int r = idx / cols, c = idx % cols;
      if (p[idx] >= o.min_score) {
        out.push_back({r, c, static_cast<float>(p[idx]), PolarGrid::bearingRadOfRow(r),
                       PolarGrid::distanceOfColumn(c)});
      }
      for (int rr = 0; rr < rows; ++rr) {
        const int dr = std::abs(rr - r), circ = std::min(dr, rows - dr);
        if (circ > o.row_window) continue;
        for (int cc = std::max(0, c - o.column_window);
             cc <= std::min(cols - 1, c + o.column_window); ++cc)
          supp[rr * cols + cc] = 0;
      }
    }
    return out;
  }
  // Upstream: rows padded with the last / first row, true-division row, one-sided column wrap.
  const int prow = rows + 2;
  std::vector<double> p(static_cast<size_t>(prow) * cols);
  const double* src = prob.data_ptr<double>();
  for (int r = 0; r < prow; ++r) {
    const int from = r == 0 ? rows - 1 : r == prow - 1 ? 0 : r - 1;
    std::copy(src + from * cols, src + (from + 1) * cols, p.begin() + r * cols);
  }
  std::vector<double> supp = p;
  for (int k = 0; k < o.max_waypoints; ++k) {
    const int idx = static_cast<int>(std::max_element(supp.begin(), supp.end()) - supp.begin());
    const double row_f = static_cast<double>(idx) / cols;  // `ix / shape[-1]` on current torch
    const int c = idx % cols, r = idx / cols;
    if (r >= 1 && r <= rows && p[idx] >= o.min_score && p[idx] > 0)
      out.push_back({r - 1, c, static_cast<float>(p[idx]), PolarGrid::bearingRadOfRow(r - 1),
                     PolarGrid::distanceOfColumn(c)});
    for (int rr = 0; rr < prow; ++rr)
      for (int cc = 0; cc < cols; ++cc) {
        const double dx = std::min(std::abs(cc - c), std::abs(cc - c + cols));
        if (dx <= o.column_window && std::abs(rr - row_f) <= o.row_window) supp[rr * cols + cc] = 0;
      }
  }
  // Two picks can name the same real cell (a row and its padding copy): keep the first.
  std::vector<Waypoint> unique;
  for (const auto& w : out) {
    bool dup = false;
    for (const auto& u : unique) dup = dup || (u.row == w.row && u.column == w.column);
    if (!dup) unique.push_back(w);
  }
  return unique;
}
}  // namespace

std::vector<Waypoint> extractWaypoints(const torch::Tensor& logits, const NmsOptions& options) {
  return pick(logits, options);
}

torch::Tensor nmsMap(const torch::Tensor& logits, const NmsOptions& options) {
  auto map = torch::zeros({PolarGrid::kRows, PolarGrid::kColumns});
  for (const auto& w : pick(logits, options)) map[w.row][w.column] = w.score;
  return map;
}

}  // namespace smartway::model
