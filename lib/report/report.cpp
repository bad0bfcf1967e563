#include "report/report.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/base64.h"
#include "core/errors.h"
#include "core/json_io.h"
#include "core/jsonl.h"
#include "eval/metrics_json.h"
#include "eval/records.h"
#include "report/report_assets.h"

namespace smartway::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string escapeHtml(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::optional<json> readIfThere(const fs::path& p) {
  if (!fs::is_regular_file(p)) return std::nullopt;
  return core::readJson(p);
}

std::string dataUrl(const fs::path& p) {
  if (!fs::is_regular_file(p)) return "";
  const std::string ext = p.extension().string();
  const std::string mime = ext == ".png" ? "image/png" : "image/jpeg";
  return "data:" + mime + ";base64," + core::base64Encode(core::readFile(p));
}

/// A number as the tables print it; "-" for a missing one.
std::string fixed(const json& j, const char* key, int decimals) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, j[key].get<double>());
  return buf;
}

struct Column {
  const char* key;
  const char* title;
  int decimals;
};

const std::vector<Column> kWaypointColumns = {
    {"num_delta_abs", "|&Delta;|", 2}, {"open_pct", "%Open", 2},    {"wayscore", "S_way", 2},
    {"chamfer", "d_C (m)", 2},         {"hausdorff", "d_H (m)", 2}, {"num_samples", "samples", 0}};
const std::vector<Column> kNavColumns = {{"TL", "TL", 2},
                                         {"NE", "NE", 2},
                                         {"OSR", "OSR", 1},
                                         {"SR", "SR", 1},
                                         {"SPL", "SPL", 2},
                                         {"nDTW", "nDTW", 2},
                                         {"SDTW", "SDTW", 2},
                                         {"collisions", "collisions", 2},
                                         {"num_episodes", "episodes", 0},
                                         {"cost_usd", "cost (USD)", 4}};

const std::vector<Column> kRobotColumns = {{"SR", "SR", 1},
                                           {"NE", "NE", 2},
                                           {"OSR", "OSR", 1},
                                           {"TL", "TL", 2},
                                           {"num_episodes", "episodes", 0}};

struct Row {
  std::string id, name;
  json values;
  bool published = false;
  std::string published_where = "MP3D";  ///< where a published row was measured
};

std::string htmlTable(const std::string& id, const std::vector<Column>& cols,
                      const std::vector<Row>& rows) {
  std::string t = "<table id=\"" + id + "\"><thead><tr><th>method</th>";
  for (const auto& c : cols) t += std::string("<th>") + c.title + "</th>";
  t += "</tr></thead><tbody>";
  for (const auto& r : rows) {
    t += "<tr data-run=\"" + escapeHtml(r.id) + "\"" + (r.published ? " class=\"published\"" : "") +
         "><td>" + escapeHtml(r.name) +
         (r.published ? " <em>(published, " + escapeHtml(r.published_where) + ")</em>" : "") +
         "</td>";
    for (const auto& c : cols)
      t += std::string("<td data-key=\"") + c.key + "\">" + fixed(r.values, c.key, c.decimals) +
           "</td>";
    t += "</tr>";
  }
  return t + "</tbody></table>";
}

std::string mdTable(const std::vector<Column>& cols, const std::vector<Row>& rows) {
  std::string t = "| method |";
  for (const auto& c : cols) {
    std::string title = c.title;
    if (title == "|&Delta;|") title = "\\|Delta\\|";
    t += " " + title + " |";
  }
  t += "\n| --- |";
  for (size_t i = 0; i < cols.size(); ++i) t += " --- |";
  t += "\n";
  for (const auto& r : rows) {
    t += "| " + r.name + (r.published ? " (published, " + r.published_where + ")" : "") + " |";
    for (const auto& c : cols) t += " " + fixed(r.values, c.key, c.decimals) + " |";
    t += "\n";
  }
  return t;
}

// SmartWay Table II (MP3D val-unseen) and Table I (the 100 Open-Nav episodes), docs/reference.md.
std::vector<Row> publishedWaypointRows() {
  return {{"published_wp_smartway",
           "SmartWay",
           {{"num_delta_abs", 1.41}, {"open_pct", 87.26}, {"chamfer", 1.03}, {"hausdorff", 1.96}},
           true},
          {"published_wp_cwp",
           "CWP / RecBERT",
           {{"num_delta_abs", 1.40}, {"open_pct", 79.86}, {"chamfer", 1.07}, {"hausdorff", 2.00}},
           true},
          {"published_wp_etpnav",
           "ETPNav",
           {{"num_delta_abs", 1.39}, {"open_pct", 84.05}, {"chamfer", 1.04}, {"hausdorff", 2.01}},
           true}};
}
std::vector<Row> publishedNavRows() {
  auto row = [](const char* id, const char* name, double tl, double ne, double osr, double sr,
                double spl) {
    return Row{id, name, {{"TL", tl}, {"NE", ne}, {"OSR", osr}, {"SR", sr}, {"SPL", spl}}, true};
  };
  return {row("published_nav_random", "Random", 8.15, 8.63, 12, 2, 1.50),
          row("published_nav_mapgpt", "MapGPT-CE-GPT4o", 12.63, 8.16, 21, 7, 5.04),
          row("published_nav_discussnav", "DiscussNav-GPT4", 6.27, 7.77, 15, 11, 10.51),
          row("published_nav_opennav", "Open-Nav-GPT4", 7.68, 6.70, 23, 19, 16.10),
          row("published_nav_smartway", "SmartWay", 13.09, 7.01, 51, 29, 22.46)};
}

// SmartWay Table IV: the real TurtleBot 4 / OAK-D Pro, 25 instructions, 2 m (docs/reference.md section 2).
std::vector<Row> publishedRobotRows() {
  return {{"published_robot_no_backtrack",
           "SmartWay w/o backtracking",
           {{"SR", 24}, {"NE", 3.28}},
           true,
           "real TurtleBot 4"},
          {"published_robot_smartway",
           "SmartWay",
           {{"SR", 36}, {"NE", 3.06}},
           true,
           "real TurtleBot 4"}};
}

// The waypoint rows of one eval_waypoint folder: the model (when `model_name` is set) and the
// untrained baselines (when `baselines`).
void addWaypointRows(std::vector<Row>& rows, const fs::path& eval_dir, const std::string& id_prefix,
                     const std::string& model_name, bool baselines) {
  if (const auto m = readIfThere(eval_dir / "metrics.json"); m && !model_name.empty())
    rows.push_back({id_prefix + "trained", model_name, *m, false});
  if (!baselines) return;
  if (const auto b = readIfThere(eval_dir / "baselines.json")) {
    if (b->contains("uniform_prior"))
      rows.push_back({id_prefix + "uniform_prior", "uniform prior (untrained)",
                      b->at("uniform_prior"), false});
    if (b->contains("free_space"))
      rows.push_back(
          {id_prefix + "free_space", "free space (untrained)", b->at("free_space"), false});
  }
}

std::string configBlock(const fs::path& dir) {
  const fs::path p = dir / "config.yaml";
  if (!fs::is_regular_file(p)) return "";
  return "<details><summary>resolved config (" + escapeHtml(p.string()) + ")</summary><pre>" +
         escapeHtml(core::readFile(p)) + "</pre></details>";
}

// The viewer's episodes of one vln run: those with a top-down map, with their steps and traces.
json viewerEpisodes(const fs::path& run, const std::string& run_name, double hfov_deg, int limit) {
  json out = json::array();
  core::readJsonl(run / "episodes.jsonl", "an episode record", [&](const json& line, int) {
    if (static_cast<int>(out.size()) >= limit) return;  // the rest are not shown
    const auto record = line.get<eval::EpisodeRecord>();
    if (record.failed()) return;
    const std::string file = core::safeFileName(record.episode_id);  // as eval_vln names them
    const std::string map = dataUrl(run / "vis" / (file + ".png"));
    if (map.empty()) return;
    std::vector<eval::TraceRecord> traces;
    core::readJsonl(run / "traces" / (file + ".jsonl"), "a trace record",
                    [&](const json& t, int) { traces.push_back(t.get<eval::TraceRecord>()); });
    json steps = json::array();
    for (size_t k = 0; k < record.steps.size(); ++k) {
      const auto& s = record.steps[k];
      json step{{"action", s.action},
                {"candidate", s.candidate},
                {"candidates", s.candidates},
                {"panorama", dataUrl(run / "vis" / file / ("step" + std::to_string(k) + ".jpg"))}};
      if (k < traces.size()) {
        step["prompt"] = traces[k].prompt;
        step["reply"] = traces[k].replies.empty() ? "" : traces[k].replies.back().text;
      }
      steps.push_back(step);
    }
    out.push_back({{"run", run_name},
                   {"id", record.episode_id},
                   {"scene", record.scene_id},
                   {"instruction", record.instruction},
                   {"metrics", record.metrics},
                   {"map", map},
                   {"hfov_deg", hfov_deg},
                   {"steps", steps}});
  });
  return out;
}

// A part of the report in both forms: HTML for report.html, markdown for report.md.
struct Section {
  std::string html, md;
};

// What ran, with which command, for how long (commands.jsonl).
Section stagesSection(const fs::path& run) {
  Section s;
  s.html =
      "<table "
      "id=\"stages\"><thead><tr><th>stage</th><th>seconds</th><th>command</th></tr></thead><tbody>";
  s.md = "## Stages\n\n| stage | seconds | command |\n| --- | --- | --- |\n";
  double total = 0;
  for (const auto& stage : core::readJsonl(run / "commands.jsonl", "a stage record")) {
    const double sec = stage.value("seconds", 0.0);
    total += sec;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", sec);
    s.html += "<tr><td>" + escapeHtml(stage.value("stage", "")) + "</td><td>" + buf +
              "</td><td><code>" + escapeHtml(stage.value("command", "")) + "</code></td></tr>";
    s.md += "| " + stage.value("stage", "") + " | " + buf + " | `" + stage.value("command", "") +
            "` |\n";
  }
  char total_buf[64];
  std::snprintf(total_buf, sizeof total_buf, "%.1f", total);
  s.html += std::string("</tbody></table><p>Total: ") + total_buf + " s.</p>";
  s.md += std::string("\nTotal: ") + total_buf + " s.\n\n";
  return s;
}

// The waypoint data build (waypoints/metrics.json).
Section dataBuildSection(const fs::path& run) {
  Section s{"<p>No waypoint data build in this run.</p>", ""};
  const auto d = readIfThere(run / "waypoints" / "metrics.json");
  if (!d) return s;
  s.html =
      "<table id=\"data\"><thead><tr><th>split</th><th>samples</th><th>waypoints per "
      "viewpoint</th></tr></thead><tbody>";
  s.md = "## Waypoint data\n\n| split | samples | waypoints per viewpoint |\n| --- | --- | --- |\n";
  const json splits =
      d->value("samples_per_split", json::object());  // named: items() of a temporary dangles
  const json per_viewpoint = d->value("waypoints_per_viewpoint", json::object());
  for (const auto& [split, n] : splits.items()) {
    const std::string wpv = fixed(per_viewpoint, split.c_str(), 2);
    s.html += "<tr data-split=\"" + split + "\"><td>" + split + "</td><td>" +
              std::to_string(n.get<int64_t>()) + "</td><td>" + wpv + "</td></tr>";
    s.md += "| " + split + " | " + std::to_string(n.get<int64_t>()) + " | " + wpv + " |\n";
  }
  const json graph = d->value("graph", json::object());
  s.html +=
      "</tbody></table><p id=\"graph-degree\">Navigation graphs: " + fixed(graph, "viewpoints", 0) +
      " viewpoints, mean degree " + fixed(graph, "mean_degree", 2) +
      " (MP3D: about 3.6 waypoints per viewpoint).</p>";
  s.md += "\nNavigation graphs: " + fixed(graph, "viewpoints", 0) + " viewpoints, mean degree " +
          fixed(graph, "mean_degree", 2) + ".\n\n";
  return s;
}

// Table II layout on the simulator camera, and the TurtleBot camera's waypoints (the
// robot-matched predictor, the habitat one across rigs). Published rows are appended to `habitat`.
struct WaypointTables {
  std::vector<Row> habitat, robot;
};
WaypointTables waypointTables(const fs::path& run, ReportSummary& summary) {
  WaypointTables t;
  addWaypointRows(t.habitat, run / "eval", "", "trained predictor", /*baselines=*/true);
  addWaypointRows(t.habitat, run / "eval_mixed_habitat", "mixed_",
                  "rig-robust predictor (both cameras)", /*baselines=*/false);
  summary.waypoint_rows = static_cast<int>(t.habitat.size());
  for (auto& r : publishedWaypointRows()) t.habitat.push_back(r);
  addWaypointRows(t.robot, run / "eval_turtlebot", "turtlebot_", "robot-matched predictor",
                  /*baselines=*/true);
  addWaypointRows(t.robot, run / "eval_turtlebot_habitat_predictor", "turtlebot_habitat_",
                  "habitat-camera predictor (resized)", /*baselines=*/false);
  addWaypointRows(t.robot, run / "eval_mixed_turtlebot", "turtlebot_mixed_",
                  "rig-robust predictor (both cameras)", /*baselines=*/false);
  summary.robot_waypoint_rows = static_cast<int>(t.robot.size());
  return t;
}

// A run whose scenes lacked a navmesh file measured on navmeshes built from the meshes, not on
// the ones published numbers used (habitat's, for MP3D): its row says so. "" otherwise.
std::string builtNavMeshNote(const json& metrics) {
  if (!metrics.contains("navmesh") || !metrics["navmesh"].is_object()) return "";
  int built = 0;
  for (const auto& origin : metrics["navmesh"]) built += origin == "built";
  if (!built) return "";
  return ", navmesh built from the mesh in " + std::to_string(built) + " of " +
         std::to_string(metrics["navmesh"].size()) + " scenes";
}

// A run some of whose episodes failed (a missing scene, a start off the navmesh, an LLM request
// that kept failing) averages the others: its row says how many are left out. "" otherwise.
std::string failedEpisodesNote(const json& metrics) {
  const int64_t failed = metrics.value("num_failed", int64_t{0});
  if (failed <= 0) return "";
  return ", " + eval::failedEpisodesText(failed, metrics.value("num_episodes", int64_t{0}));
}

// Table I layout: one row per vln run, in name order; robot-protocol runs go to Table IV. Also
// each run's viewer episodes and config. Published rows are appended to both tables.
struct NavigationRuns {
  std::vector<Row> nav, robot;
  bool have_robot = false;  ///< a measured robot row (the published ones alone show nothing)
  json episodes = json::array();
  std::string configs_html;
};
NavigationRuns navigationRuns(const fs::path& run, int episodes_per_run, ReportSummary& summary) {
  NavigationRuns n;
  std::vector<fs::path> vln_runs;
  if (fs::is_directory(run / "vln"))
    for (const auto& e : fs::directory_iterator(run / "vln"))
      if (fs::is_regular_file(e.path() / "metrics.json")) vln_runs.push_back(e.path());
  std::sort(vln_runs.begin(), vln_runs.end());
  for (const auto& dir : vln_runs) {
    auto m = core::readJson(dir / "metrics.json");
    const std::string name = dir.filename().string();
    if (m.contains("llm") && m["llm"].is_object()) m["cost_usd"] = m["llm"].value("cost_usd", 0.0);
    const auto protocol = core::enumFromName(eval::kProtocolNames, m.value("protocol", ""));
    (protocol == eval::Protocol::kRobot ? n.robot : n.nav)
        .push_back({name,
                    name + " (" + m.value("navigator", "?") + " / " + m.value("candidates", "?") +
                        " / " + m.value("protocol", "?") + ")" + builtNavMeshNote(m) +
                        failedEpisodesNote(m),
                    m, false});
    double hfov = 90;
    if (m.contains("camera_rig"))
      hfov = m["camera_rig"]
                 .value("evaluation", json::object())
                 .value("rgb", json::object())
                 .value("hfov_deg", 90.0);
    for (auto& ep : viewerEpisodes(dir, name, hfov, episodes_per_run)) n.episodes.push_back(ep);
    n.configs_html += "<h4>" + escapeHtml(name) + "</h4>" + configBlock(dir);
  }
  summary.navigation_rows = static_cast<int>(n.nav.size());
  summary.robot_rows = static_cast<int>(n.robot.size());
  summary.viewer_episodes = static_cast<int>(n.episodes.size());
  n.have_robot = !n.robot.empty();
  for (auto& r : publishedNavRows()) n.nav.push_back(r);
  for (auto& r : publishedRobotRows()) n.robot.push_back(r);
  return n;
}

// The loss curves and the first `heatmaps` predicted heatmaps over the panorama.
std::string figuresHtml(const fs::path& run, int heatmaps) {
  std::string figures;
  const std::string loss = dataUrl(run / "train" / "loss.png");
  if (!loss.empty())
    figures += "<h3>Training loss</h3><img class=\"fig\" id=\"loss\" alt=\"loss curves\" src=\"" +
               loss + "\">";
  std::vector<fs::path> heat;
  if (fs::is_directory(run / "eval" / "vis"))
    for (const auto& e : fs::directory_iterator(run / "eval" / "vis"))
      if (e.path().extension() == ".png") heat.push_back(e.path());
  std::sort(heat.begin(), heat.end());
  if (!heat.empty()) figures += "<h3>Predicted heatmaps over the panorama (unseen houses)</h3>";
  for (size_t i = 0; i < heat.size() && static_cast<int>(i) < heatmaps; ++i)
    figures += "<p>" + escapeHtml(heat[i].filename().string()) +
               "</p><img class=\"fig heatmap\" src=\"" + dataUrl(heat[i]) + "\">";
  return figures;
}

// The viewer's data as JSON that cannot close the <script> element holding it.
std::string scriptSafeJson(const json& j) {
  std::string text = j.dump();
  for (size_t pos = 0; (pos = text.find("</", pos)) != std::string::npos; pos += 3)
    text.replace(pos, 2, "<\\/");
  return text;
}

constexpr const char* kRobotNote =
    "The robot protocol (configs/vln/robot.yaml): the TurtleBot 4 / OAK-D Pro camera at 0.70 m, "
    "SmartWay-Code's loop, success within 2 m. Published rows are SmartWay on the real robot (25 "
    "instructions, GPT-4o), for scale only.";

// report.md: results first; the stages and the data build close it.
std::string reportMarkdown(const ReportConfig& c, const WaypointTables& wp,
                           const NavigationRuns& nav, const Section& stages, const Section& data) {
  std::string md = "# " + c.title + "\n\n";
  md += "## Waypoints (Table II layout, unseen houses)\n\n" +
        mdTable(kWaypointColumns, wp.habitat) + "\n";
  if (!wp.robot.empty())
    md += "## Waypoints on the TurtleBot 4 / OAK-D Pro camera (unseen houses)\n\n" +
          mdTable(kWaypointColumns, wp.robot) + "\n";
  md += "## Navigation (Table I layout, unseen houses)\n\n" + mdTable(kNavColumns, nav.nav) + "\n";
  md +=
      "Published rows are SmartWay's (MP3D, GPT-4o), for scale only: these are procedural houses "
      "with generated instructions.\n\n";
  if (nav.have_robot)
    md += "## Navigation on the robot (Table IV layout, unseen houses)\n\n" +
          mdTable(kRobotColumns, nav.robot) + "\n" + kRobotNote + "\n";
  return md + "\n" + stages.md + data.md;
}

// report.html: the tables and the episode viewer first, then figures, what ran and the configs.
std::string reportHtml(const ReportConfig& c, const WaypointTables& wp, const NavigationRuns& nav,
                       const Section& stages, const Section& data) {
  const fs::path& run = c.run_dir;
  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string html = "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
                     escapeHtml(c.title) + "</title><style>" + kReportCss +
                     "</style></head><body><h1>" + escapeHtml(c.title) + "</h1><p>Generated " +
                     when + " from <code>" + escapeHtml(run.string()) +
                     "</code>; every number below is read from that folder's files.</p>"
                     "<p id=\"errors\"></p>";
  html += "<h2>Waypoints (Table II layout, unseen houses)</h2>" +
          htmlTable("waypoint-table", kWaypointColumns, wp.habitat) + configBlock(run / "train") +
          configBlock(run / "eval");
  html += "<h2>Navigation (Table I layout, unseen houses)</h2>" +
          htmlTable("navigation-table", kNavColumns, nav.nav) +
          "<p>Published rows are SmartWay's (MP3D val-unseen, GPT-4o), beside for scale: these "
          "runs are procedural houses with generated instructions.</p>";
  if (!wp.robot.empty())
    html += "<h2>Waypoints on the TurtleBot 4 / OAK-D Pro camera (unseen houses)</h2>" +
            htmlTable("robot-waypoint-table", kWaypointColumns, wp.robot) +
            configBlock(run / "train_turtlebot");
  if (nav.have_robot)
    html += "<h2>Navigation on the robot (Table IV layout, unseen houses)</h2>" +
            htmlTable("robot-table", kRobotColumns, nav.robot) + "<p>" + kRobotNote + "</p>";
  html +=
      "<section id=\"viewer-section\"><h2>Episode viewer</h2><p><label>Episode <select "
      "id=\"episode-select\"></select></label></p><div id=\"episode-view\"></div></section>";
  html += figuresHtml(run, c.heatmaps) + "<h2>What ran</h2>" + stages.html +
          "<h2>Waypoint data</h2>" + data.html + "<h2>Configs of the navigation runs</h2>" +
          nav.configs_html;
  html += "<script type=\"application/json\" id=\"report-data\">" +
          scriptSafeJson(json{{"episodes", nav.episodes}}) + "</script><script>" + kReportJs +
          "</script></body></html>\n";
  return html;
}

}  // namespace

ReportSummary writeReport(const ReportConfig& c) {
  const fs::path& run = c.run_dir;
  if (!fs::is_directory(run))
    throw core::InputError("report: " + run.string() + " is not a run folder");
  ReportSummary summary;
  const Section stages = stagesSection(run);
  const Section data = dataBuildSection(run);
  const WaypointTables wp = waypointTables(run, summary);
  const NavigationRuns nav = navigationRuns(run, c.episodes_per_run, summary);
  core::writeFileAtomic(run / "report.html", reportHtml(c, wp, nav, stages, data));
  core::writeFileAtomic(run / "report.md", reportMarkdown(c, wp, nav, stages, data));
  return summary;
}

}  // namespace smartway::report
