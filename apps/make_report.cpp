// make_report: the demo's report a person reads in a browser (report/report.h).
//   make_report --run runs/demo      -> runs/demo/report.html (self-contained) and report.md

#include <iostream>

#include "core/run.h"
#include "report/report.h"

using namespace smartway;

int main(int argc, char** argv) {
  report::ReportConfig config;
  return core::runApp(
      "make_report", "Write report.html and report.md from a demo run folder", argc, argv,
      [&](core::AppFlags& flags) {
        flags.option("--run", config.run_dir, "The run folder (scripts/demo.sh's runs/demo)")
            .required();
        flags
            .option("--episodes-per-run", config.episodes_per_run,
                    "Episodes of each vln run in the viewer")
            .range(0, 1000);
      },
      [&](core::Run& run) {
        run.finishConfig();
        const auto s = report::writeReport(config);
        std::cout << "make_report: " << (config.run_dir / "report.html").string() << " ("
                  << s.waypoint_rows << " waypoint rows, " << s.navigation_rows
                  << " navigation rows, " << s.viewer_episodes
                  << " episodes in the viewer) and report.md\n";
        return 0;
      });
}
