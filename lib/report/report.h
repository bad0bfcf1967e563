#pragma once
// Layer report: the run report a person reads. Reads only a run folder's files; never runs a
// simulator, network or navigator.
//
// Builds `report.html` (one self-contained file: images embedded as data URLs, no network, no
// server) and `report.md` (the tables, for terminals) from a demo run folder:
//   commands.jsonl          {stage, command, seconds} per stage (scripts/demo.sh writes it)
//   waypoints/metrics.json  the data build (samples, waypoints per viewpoint, graph degree)
//   train/metrics.jsonl, train/loss.png
//   eval/metrics.json, eval/baselines.json, eval/vis/*.png     (Table II layout)
//   vln/<run>/metrics.json, episodes.jsonl, vis/, traces/      (Table I layout, episode viewer;
//                           runs of protocol robot: Table IV layout)
//   eval_turtlebot/, eval_turtlebot_habitat_predictor/         (waypoints on the TurtleBot camera)
//   eval_mixed_turtlebot/, eval_mixed_habitat/                 (the rig-robust predictor, when run)
// Every number comes from those files; a missing part is reported as not run. The published rows
// (SmartWay Tables I and II, MP3D val-unseen; Table IV, the real robot) stand beside the measured ones, marked published.
#include <filesystem>
#include <string>

namespace smartway::report {

struct ReportConfig {
  std::filesystem::path run_dir;  ///< the demo's run folder (runs/demo)
  std::string title = "SmartWay C++ demo report";
  int episodes_per_run = 6;  ///< episodes of each vln run in the viewer, [0, 1000]
  int heatmaps = 4;          ///< eval/vis pictures shown, [0, 100]
};

struct ReportSummary {
  int waypoint_rows = 0, navigation_rows = 0, viewer_episodes = 0;
  int robot_waypoint_rows = 0,
      robot_rows = 0;  ///< the TurtleBot camera's waypoint rows, Table IV's rows
};

/// Writes run_dir/report.html and run_dir/report.md atomically. InputError for a run folder that
/// does not exist or a metrics file that is not JSON (named).
ReportSummary writeReport(const ReportConfig& config);

}  // namespace smartway::report
