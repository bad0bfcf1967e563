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
  std::map<std::string, std::string> instructions;
  for (const auto& record : core::readJsonl(run / "episodes.jsonl", "an episode record")) {
    if (static_cast<int>(out.size()) >= limit) break;
    if (record.contains("error")) continue;
    const std::string file =
        core::safeFileName(record.at("episode_id").get<std::string>());  // as eval_vln names them
    const std::string map = dataUrl(run / "vis" / (file + ".png"));
    if (map.empty()) continue;
    const auto traces = core::readJsonl(run / "traces" / (file + ".jsonl"), "a trace record");
    json steps = json::array();
    const auto& rec_steps = record.at("steps");
    for (size_t k = 0; k < rec_steps.size(); ++k) {
      const auto& s = rec_steps[k];
      json step{{"action", s.at("action")},
                {"candidate", s.at("candidate")},
                {"candidates", s.at("candidates")},
                {"panorama", dataUrl(run / "vis" / file / ("step" + std::to_string(k) + ".jpg"))}};
      if (k < traces.size()) {
        step["prompt"] = traces[k].value("prompt", "");
        const auto& replies = traces[k].value("replies", json::array());
        step["reply"] = replies.empty() ? "" : replies.back().value("text", "");
      }
      steps.push_back(step);
    }
    out.push_back({{"run", run_name},
                   {"id", record.at("episode_id")},
                   {"scene", record.value("scene_id", "")},
                   {"instruction", record.value("instruction", "")},
                   {"metrics", record.at("metrics")},
                   {"map", map},
                   {"hfov_deg", hfov_deg},
                   {"steps", steps}});
  }
  return out;
}

const char* kStyle = R"(
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1250px;color:#222}
table{border-collapse:collapse;margin:.6em 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th:first-child,td:first-child{text-align:left}tr.published{color:#777;background:#f6f6f6}
img.fig{max-width:100%;border:1px solid #ddd}pre{white-space:pre-wrap;background:#f7f7f7;padding:.5em;max-height:24em;overflow:auto}
.pano{position:relative;display:inline-block}.pano img{display:block;max-width:100%}
.marker{position:absolute;top:2px;transform:translateX(-50%);background:#ff8c00;color:#fff;border-radius:3px;padding:0 4px;font:bold 12px sans-serif}
.marker.chosen{background:#1565c0}.step{border-top:1px solid #ddd;padding:.4em 0}#errors{color:#b00}
.viewer-head{display:flex;gap:1em;align-items:flex-start}.viewer-head img{max-width:420px}
)";

const char* kScript = R"JS(
(function () {
  var errors = [];
  window.addEventListener('error', function (e) {
    errors.push(String(e.message));
    document.getElementById('errors').textContent = 'script errors: ' + errors.join('; ');
  });
  var D = JSON.parse(document.getElementById('report-data').textContent);
  var select = document.getElementById('episode-select');
  var view = document.getElementById('episode-view');
  function el(tag, text, cls) { var e = document.createElement(tag); if (text !== undefined) e.textContent = text; if (cls) e.className = cls; return e; }
  function letter(i) { return String.fromCharCode(65 + i); }
  // Where a bearing falls in the strip of 12 views (view k faces k*30 deg clockwise).
  function stripX(bearing, hfov) {
    var k = ((Math.round(bearing / 30) % 12) + 12) % 12;
    var off = bearing - 30 * k; if (off > 180) off -= 360; if (off < -180) off += 360;
    var frac = 0.5 + 0.5 * Math.tan(off * Math.PI / 180) / Math.tan(hfov * Math.PI / 360);
    return (k + Math.min(1, Math.max(0, frac))) / 12 * 100;
  }
  function show(i) {
    var ep = D.episodes[i];
    view.innerHTML = '';
    if (!ep) { view.appendChild(el('p', 'No episode pictures in this run.')); return; }
    var head = el('div', undefined, 'viewer-head');
    var map = el('img'); map.src = ep.map; map.alt = 'top-down map'; map.id = 'episode-map';
    var info = el('div');
    info.appendChild(el('h3', ep.run + ' / ' + ep.id));
    var ins = el('p', ep.instruction || '(no instruction recorded)'); ins.id = 'episode-instruction'; info.appendChild(ins);
    var m = ep.metrics;
    info.appendChild(el('p', 'NE ' + m.NE.toFixed(2) + ' m, SR ' + (m.success ? 1 : 0) + ', SPL ' + m.SPL.toFixed(2) +
                               ', nDTW ' + m.nDTW.toFixed(2) + ', TL ' + m.TL.toFixed(2) + ' m, ' + ep.steps.length + ' steps'));
    head.appendChild(map); head.appendChild(info); view.appendChild(head);
    ep.steps.forEach(function (s, k) {
      var box = el('div', undefined, 'step');
      var chosen = s.action === 'move' ? ' ' + letter(s.candidate) : '';
      box.appendChild(el('h4', 'Step ' + (k + 1) + ': ' + s.action + chosen));
      if (s.panorama) {
        var pano = el('div', undefined, 'pano'); var img = el('img'); img.src = s.panorama; pano.appendChild(img);
        s.candidates.forEach(function (c, j) {
          var mk = el('span', letter(j), 'marker' + (s.action === 'move' && j === s.candidate ? ' chosen' : ''));
          mk.style.left = stripX(c.bearing_deg, ep.hfov_deg) + '%'; mk.title = c.distance_m.toFixed(2) + ' m';
          pano.appendChild(mk);
        });
        box.appendChild(pano);
      }
      var t = el('table'); var hr = el('tr');
      ['option', 'bearing (deg)', 'distance (m)', 'tags'].forEach(function (h) { hr.appendChild(el('th', h)); });
      t.appendChild(hr);
      s.candidates.forEach(function (c, j) {
        var r = el('tr'); r.appendChild(el('td', letter(j) + (s.action === 'move' && j === s.candidate ? ' (chosen)' : '')));
        r.appendChild(el('td', c.bearing_deg.toFixed(0))); r.appendChild(el('td', c.distance_m.toFixed(2)));
        r.appendChild(el('td', (c.tags || []).join(', '))); t.appendChild(r);
      });
      box.appendChild(t);
      if (s.prompt) {
        var d = el('details'); d.appendChild(el('summary', 'prompt')); d.appendChild(el('pre', s.prompt)); box.appendChild(d);
        box.appendChild(el('p', 'reply:')); box.appendChild(el('pre', s.reply, 'reply'));
      }
      view.appendChild(box);
    });
  }
  D.episodes.forEach(function (ep, i) {
    var o = el('option', ep.run + ' / ' + ep.id); o.value = String(i); select.appendChild(o);
  });
  select.addEventListener('change', function () {
    show(Number(select.value));
    history.replaceState(null, '', '#episode=' + select.value + (/only=viewer/.test(location.hash) ? '&only=viewer' : ''));
  });
  var m = /episode=(\d+)/.exec(location.hash);
  var start = m ? Math.min(Number(m[1]), Math.max(0, D.episodes.length - 1)) : 0;
  select.value = String(start);
  select.dispatchEvent(new Event('change'));
  // #...&only=viewer shows the viewer alone (for screenshots).
  if (/only=viewer/.test(location.hash))
    Array.prototype.forEach.call(document.body.children, function (c) {
      if (c.id !== 'viewer-section' && c.tagName !== 'SCRIPT') c.style.display = 'none';
    });
  document.body.setAttribute('data-rendered', errors.length ? 'with-errors' : 'yes');
})();
)JS";

}  // namespace

ReportSummary writeReport(const ReportConfig& c) {
  const fs::path& run = c.run_dir;
  if (!fs::is_directory(run))
    throw core::InputError("report: " + run.string() + " is not a run folder");
  ReportSummary summary;
  std::string html, md;
  md += "# " + c.title + "\n\n";

  // What ran, with which command, for how long.
  std::string stages =
      "<table "
      "id=\"stages\"><thead><tr><th>stage</th><th>seconds</th><th>command</th></tr></thead><tbody>";
  // Results first; what ran and the data build close the report (md_after, and the HTML order).
  std::string md_after = "## Stages\n\n| stage | seconds | command |\n| --- | --- | --- |\n";
  double total = 0;
  for (const auto& s : core::readJsonl(run / "commands.jsonl", "a stage record")) {
    const double sec = s.value("seconds", 0.0);
    total += sec;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", sec);
    stages += "<tr><td>" + escapeHtml(s.value("stage", "")) + "</td><td>" + buf +
              "</td><td><code>" + escapeHtml(s.value("command", "")) + "</code></td></tr>";
    md_after +=
        "| " + s.value("stage", "") + " | " + buf + " | `" + s.value("command", "") + "` |\n";
  }
  char total_buf[64];
  std::snprintf(total_buf, sizeof total_buf, "%.1f", total);
  stages += std::string("</tbody></table><p>Total: ") + total_buf + " s.</p>";
  md_after += std::string("\nTotal: ") + total_buf + " s.\n\n";

  // The data build.
  std::string data = "<p>No waypoint data build in this run.</p>";
  if (const auto d = readIfThere(run / "waypoints" / "metrics.json")) {
    data =
        "<table id=\"data\"><thead><tr><th>split</th><th>samples</th><th>waypoints per "
        "viewpoint</th></tr></thead><tbody>";
    md_after +=
        "## Waypoint data\n\n| split | samples | waypoints per viewpoint |\n| --- | --- | --- |\n";
    const json splits =
        d->value("samples_per_split", json::object());  // named: items() of a temporary dangles
    const json per_viewpoint = d->value("waypoints_per_viewpoint", json::object());
    for (const auto& [split, n] : splits.items()) {
      const std::string wpv = fixed(per_viewpoint, split.c_str(), 2);
      data += "<tr data-split=\"" + split + "\"><td>" + split + "</td><td>" +
              std::to_string(n.get<int64_t>()) + "</td><td>" + wpv + "</td></tr>";
      md_after += "| " + split + " | " + std::to_string(n.get<int64_t>()) + " | " + wpv + " |\n";
    }
    const json graph = d->value("graph", json::object());
    data += "</tbody></table><p id=\"graph-degree\">Navigation graphs: " +
            fixed(graph, "viewpoints", 0) + " viewpoints, mean degree " +
            fixed(graph, "mean_degree", 2) + " (MP3D: about 3.6 waypoints per viewpoint).</p>";
    md_after += "\nNavigation graphs: " + fixed(graph, "viewpoints", 0) +
                " viewpoints, mean degree " + fixed(graph, "mean_degree", 2) + ".\n\n";
  }

  // Table II layout.
  std::vector<Row> wp;
  addWaypointRows(wp, run / "eval", "", "trained predictor", /*baselines=*/true);
  addWaypointRows(wp, run / "eval_mixed_habitat", "mixed_", "rig-robust predictor (both cameras)",
                  false);
  summary.waypoint_rows = static_cast<int>(wp.size());
  for (auto& r : publishedWaypointRows()) wp.push_back(r);
  md += "## Waypoints (Table II layout, unseen houses)\n\n" + mdTable(kWaypointColumns, wp) + "\n";

  // The TurtleBot camera's waypoints: the robot-matched predictor, the habitat one across rigs.
  std::vector<Row> robot_wp;
  addWaypointRows(robot_wp, run / "eval_turtlebot", "turtlebot_", "robot-matched predictor",
                  /*baselines=*/true);
  addWaypointRows(robot_wp, run / "eval_turtlebot_habitat_predictor", "turtlebot_habitat_",
                  "habitat-camera predictor (resized)", /*baselines=*/false);
  addWaypointRows(robot_wp, run / "eval_mixed_turtlebot", "turtlebot_mixed_",
                  "rig-robust predictor (both cameras)", /*baselines=*/false);
  summary.robot_waypoint_rows = static_cast<int>(robot_wp.size());
  if (!robot_wp.empty())
    md += "## Waypoints on the TurtleBot 4 / OAK-D Pro camera (unseen houses)\n\n" +
          mdTable(kWaypointColumns, robot_wp) + "\n";

  // Table I layout: one row per vln run, in name order; robot-protocol runs go to Table IV.
  std::vector<Row> nav, robot;
  json episodes = json::array();
  std::vector<fs::path> vln_runs;
  if (fs::is_directory(run / "vln"))
    for (const auto& e : fs::directory_iterator(run / "vln"))
      if (fs::is_regular_file(e.path() / "metrics.json")) vln_runs.push_back(e.path());
  std::sort(vln_runs.begin(), vln_runs.end());
  std::string vln_configs;
  for (const auto& dir : vln_runs) {
    auto m = core::readJson(dir / "metrics.json");
    const std::string name = dir.filename().string();
    if (m.contains("llm") && m["llm"].is_object()) m["cost_usd"] = m["llm"].value("cost_usd", 0.0);
    (m.value("protocol", "") == "robot" ? robot : nav)
        .push_back({name,
                    name + " (" + m.value("navigator", "?") + " / " + m.value("candidates", "?") +
                        " / " + m.value("protocol", "?") + ")",
                    m, false});
    double hfov = 90;
    if (m.contains("camera_rig"))
      hfov = m["camera_rig"]
                 .value("evaluation", json::object())
                 .value("rgb", json::object())
                 .value("hfov_deg", 90.0);
    for (auto& ep : viewerEpisodes(dir, name, hfov, c.episodes_per_run)) episodes.push_back(ep);
    vln_configs += "<h4>" + escapeHtml(name) + "</h4>" + configBlock(dir);
  }
  summary.navigation_rows = static_cast<int>(nav.size());
  summary.robot_rows = static_cast<int>(robot.size());
  summary.viewer_episodes = static_cast<int>(episodes.size());
  for (auto& r : publishedNavRows()) nav.push_back(r);
  md += "## Navigation (Table I layout, unseen houses)\n\n" + mdTable(kNavColumns, nav) + "\n";
  md +=
      "Published rows are SmartWay's (MP3D, GPT-4o), for scale only: these are procedural houses "
      "with generated "
      "instructions.\n\n";
  const bool have_robot = !robot.empty();
  for (auto& r : publishedRobotRows()) robot.push_back(r);
  const char* robot_note =
      "The robot protocol (configs/vln/robot.yaml): the TurtleBot 4 / OAK-D Pro camera at 0.70 m, "
      "SmartWay-Code's loop, "
      "success within 2 m. Published rows are SmartWay on the real robot (25 instructions, "
      "GPT-4o), for scale only.";
  if (have_robot)
    md += "## Navigation on the robot (Table IV layout, unseen houses)\n\n" +
          mdTable(kRobotColumns, robot) + "\n" + robot_note + "\n";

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
  for (size_t i = 0; i < heat.size() && static_cast<int>(i) < c.heatmaps; ++i)
    figures += "<p>" + escapeHtml(heat[i].filename().string()) +
               "</p><img class=\"fig heatmap\" src=\"" + dataUrl(heat[i]) + "\">";

  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string data_json = json{{"episodes", episodes}}.dump();
  for (size_t pos = 0; (pos = data_json.find("</", pos)) != std::string::npos; pos += 3)
    data_json.replace(pos, 2, "<\\/");

  html =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
      escapeHtml(c.title) + "</title><style>" + kStyle + "</style></head><body><h1>" +
      escapeHtml(c.title) + "</h1><p>Generated " + when + " from <code>" +
      escapeHtml(run.string()) +
      "</code>; every number below is read from that folder's files.</p>"
      "<p id=\"errors\"></p>"
      "<h2>Waypoints (Table II layout, unseen houses)</h2>" +
      htmlTable("waypoint-table", kWaypointColumns, wp) + configBlock(run / "train") +
      configBlock(run / "eval") + "<h2>Navigation (Table I layout, unseen houses)</h2>" +
      htmlTable("navigation-table", kNavColumns, nav) +
      "<p>Published rows are SmartWay's (MP3D val-unseen, GPT-4o), beside for scale: these runs "
      "are procedural houses "
      "with generated instructions.</p>" +
      (robot_wp.empty()
           ? std::string()
           : "<h2>Waypoints on the TurtleBot 4 / OAK-D Pro camera (unseen houses)</h2>" +
                 htmlTable("robot-waypoint-table", kWaypointColumns, robot_wp) +
                 configBlock(run / "train_turtlebot")) +
      (have_robot ? "<h2>Navigation on the robot (Table IV layout, unseen houses)</h2>" +
                        htmlTable("robot-table", kRobotColumns, robot) + "<p>" + robot_note + "</p>"
                  : std::string()) +
      "<section id=\"viewer-section\"><h2>Episode viewer</h2><p><label>Episode <select "
      "id=\"episode-select\"></select></label></p>"
      "<div id=\"episode-view\"></div></section>" +
      figures + "<h2>What ran</h2>" + stages + "<h2>Waypoint data</h2>" + data +
      "<h2>Configs of the navigation runs</h2>" + vln_configs +
      "<script type=\"application/json\" id=\"report-data\">" + data_json + "</script><script>" +
      kScript + "</script></body></html>\n";
  core::writeFileAtomic(run / "report.html", html);
  core::writeFileAtomic(run / "report.md", md + "\n" + md_after);
  return summary;
}

}  // namespace smartway::report
