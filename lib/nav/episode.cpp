#include "nav/episode.h"

#include <cctype>

#include <zlib.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_io.h"

namespace smartway::nav {
namespace {
// Where R2R-CE files come from, for a user whose path is wrong (our files: gen_episodes).
constexpr const char* kEpisodeSources =
    " (R2R-CE: the 100 zero-shot episodes and their gt file from YanyuanQiao/Open-Nav, MIT; all of "
    "R2R-CE from jacobkrantz/VLN-CE's R2R_VLNCE_v1-2_preprocessed; the embedded default: "
    "gen_episodes)";
}  // namespace

namespace fs = std::filesystem;
using core::InputError;

namespace {
// A malformed field; loadEpisodes turns it into an InputError naming the file and episode.
struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<core::Vec3> path(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw Malformed(what + " must be a list of [x, y, z]");
  std::vector<core::Vec3> out;
  out.reserve(j.size());
  for (const auto& p : j) out.push_back(core::vec3FromJson(p, what));
  return out;
}

std::string idText(const nlohmann::json& id) {
  if (id.is_number_integer()) return std::to_string(id.get<int64_t>());
  if (id.is_string()) return id.get<std::string>();
  throw Malformed("episode_id must be an integer or a string");
}

Episode parseEpisode(const nlohmann::json& e) {
  Episode ep;
  ep.id = idText(e.at("episode_id"));
  if (e.contains("trajectory_id") && e.at("trajectory_id").is_number_integer())
    ep.trajectory_id = e.at("trajectory_id");
  ep.scene_id = e.at("scene_id").get<std::string>();
  ep.start_position = core::vec3FromJson(e.at("start_position"), "start_position");
  const auto& q = e.at("start_rotation");
  if (!q.is_array() || q.size() != 4) throw Malformed("start_rotation must be [x, y, z, w]");
  for (int k = 0; k < 4; ++k) ep.start_rotation[k] = q.at(k).get<double>();
  ep.start_yaw = core::yawOfQuaternion(ep.start_rotation[1], ep.start_rotation[3]);
  if (e.contains("info") && e.at("info").contains("geodesic_distance"))
    ep.geodesic_distance = e.at("info").at("geodesic_distance").get<double>();
  const auto& goals = e.at("goals");
  if (!goals.is_array() || goals.empty()) throw Malformed("goals must hold at least one goal");
  ep.goal = core::vec3FromJson(goals.at(0).at("position"), "goals[0].position");
  if (goals.at(0).contains("radius") && !goals.at(0).at("radius").is_null())
    ep.goal_radius = goals.at(0).at("radius").get<double>();
  if (e.contains("reference_path"))
    ep.reference_path = path(e.at("reference_path"), "reference_path");
  ep.instruction = e.at("instruction").at("instruction_text").get<std::string>();
  return ep;
}

void writeGzip(const fs::path& path, const std::string& text) {
  core::writeAtomic(path, [&](const fs::path& tmp) {
    gzFile f = gzopen(tmp.c_str(), "wb");
    if (!f) throw core::EnvironmentError("cannot open " + tmp.string());
    const int written = gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
    if (gzclose(f) != Z_OK || written != static_cast<int>(text.size()))
      throw core::EnvironmentError("cannot write " + tmp.string() + " (disk full?)");
  });
}

}  // namespace

std::vector<Episode> loadEpisodes(const fs::path& file, const fs::path& gt_file) {
  if (!fs::exists(file))
    throw InputError("episode file not found: " + file.string() + kEpisodeSources);
  const auto root = core::readJson(file);
  if (!root.is_object() || !root.contains("episodes") || !root.at("episodes").is_array())
    throw InputError("episode file " + file.string() + " has no \"episodes\" list");
  std::vector<Episode> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < root.at("episodes").size(); ++i) {
    const auto& e = root.at("episodes")[i];
    std::string which = "episode #" + std::to_string(i);
    try {
      if (e.is_object() && e.contains("episode_id"))
        which = "episode " + idText(e.at("episode_id"));
      out.push_back(parseEpisode(e));
    } catch (const std::exception& ex) {  // nlohmann's type/missing-key errors and our own
      throw InputError("episode file " + file.string() + ": " + which +
                       " is malformed: " + ex.what());
    }
    if (!seen.insert(out.back().id).second)
      throw InputError("episode file " + file.string() + ": episode id " + out.back().id +
                       " appears twice");
  }
  if (gt_file.empty()) return out;
  if (!fs::exists(gt_file))
    throw InputError("ground-truth file not found: " + gt_file.string() + kEpisodeSources);
  const auto gt = core::readJson(gt_file);
  if (!gt.is_object())
    throw InputError("ground-truth file " + gt_file.string() + " is not a map of episode ids");
  for (auto& ep : out) {
    if (!gt.contains(ep.id))
      throw InputError("ground-truth file " + gt_file.string() + " has no entry for episode " +
                       ep.id);
    const auto& g = gt.at(ep.id);
    try {
      ep.gt_locations = path(g.at("locations"), "locations");
      if (g.contains("actions")) ep.gt_actions = g.at("actions").get<std::vector<int>>();
      if (g.contains("forward_steps"))
        ep.gt_forward_steps = core::intFromJson(g.at("forward_steps"), "forward_steps");
    } catch (const std::exception& ex) {
      throw InputError("ground-truth file " + gt_file.string() + ": episode " + ep.id +
                       " is malformed: " + ex.what());
    }
  }
  return out;
}

void writeEpisodes(const std::vector<Episode>& episodes, const fs::path& file,
                   const fs::path& gt_file) {
  nlohmann::json list = nlohmann::json::array(), gt = nlohmann::json::object();
  for (const auto& ep : episodes) {
    nlohmann::json ref = nlohmann::json::array(), loc = nlohmann::json::array();
    for (const auto& p : ep.reference_path) ref.push_back(core::vec3Json(p));
    for (const auto& p : ep.gt_locations) loc.push_back(core::vec3Json(p));
    nlohmann::json id;
    try {
      id = std::stoll(ep.id);  // numeric ids stay numbers, as in VLN-CE
    } catch (const std::exception&) {
      id = ep.id;
    }
    list.push_back(
        {{"episode_id", id},
         {"trajectory_id", ep.trajectory_id},
         {"scene_id", ep.scene_id},
         {"start_position", core::vec3Json(ep.start_position)},
         {"start_rotation", ep.start_rotation},
         {"info", {{"geodesic_distance", ep.geodesic_distance}}},
         {"goals", {{{"position", core::vec3Json(ep.goal)}, {"radius", ep.goal_radius}}}},
         {"reference_path", ref},
         {"instruction",
          {{"instruction_text", ep.instruction},
           {"instruction_tokens", nlohmann::json::array()}}}});
    gt[ep.id] = {
        {"locations", loc}, {"actions", ep.gt_actions}, {"forward_steps", ep.gt_forward_steps}};
  }
  writeGzip(
      file,
      nlohmann::json{{"episodes", list}, {"instruction_vocab", nlohmann::json::object()}}.dump());
  writeGzip(gt_file, gt.dump());
}

std::vector<Episode> selectEpisodes(const std::vector<Episode>& episodes, const EpisodeSubset& s) {
  std::vector<Episode> picked;
  if (!s.ids_file.empty()) {
    std::ifstream in(s.ids_file);
    if (!in) throw InputError("episode id list not found: " + s.ids_file.string());
    std::set<std::string> known;
    for (const auto& e : episodes) known.insert(e.id);
    std::set<std::string> wanted;
    for (std::string line; std::getline(in, line);) {
      const auto a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
      if (a == std::string::npos || line[a] == '#') continue;
      const std::string id = line.substr(a, b - a + 1);
      if (!known.count(id))
        throw InputError("episode id list " + s.ids_file.string() + ": unknown episode id " + id);
      wanted.insert(id);
    }
    for (const auto& e : episodes)
      if (wanted.count(e.id)) picked.push_back(e);
  } else {
    picked = episodes;
  }
  if (s.limit > 0 && static_cast<int>(picked.size()) > s.limit)
    picked.resize(static_cast<size_t>(s.limit));
  if (s.shard_count > 1) {
    std::vector<Episode> shard;
    for (size_t i = 0; i < picked.size(); ++i)
      if (static_cast<int>(i % s.shard_count) == s.shard_index) shard.push_back(picked[i]);
    picked = std::move(shard);
  }
  return picked;
}

EpisodeSubset parseShard(const std::string& text, EpisodeSubset subset) {
  const auto fail = [&] {
    return InputError("--shard must be i/n with 0 <= i < n, got '" + text + "'");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) throw fail();
  const auto digits = [](const std::string& t) {
    return t.find_first_not_of("0123456789") == std::string::npos && t.size() < 9;
  };
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  if (!digits(a) || !digits(b)) throw fail();
  const int i = std::stoi(a), n = std::stoi(b);
  if (n < 1 || i >= n) throw fail();
  subset.shard_index = i;
  subset.shard_count = n;
  return subset;
}

void checkSceneId(const std::string& scene_id) {
  const fs::path id(scene_id);
  if (scene_id.empty() || id.is_absolute())
    throw InputError("scene id '" + scene_id + "' must be a relative path");
  for (const auto& part : id)
    if (part == "..") throw InputError("scene id '" + scene_id + "' would leave scenes_dir");
}

fs::path resolveScenePath(const std::string& scene_id, const fs::path& scenes_dir) {
  checkSceneId(scene_id);
  const fs::path id(scene_id);
  std::vector<fs::path> candidates{scenes_dir / id};
  if (id.has_extension() && std::distance(id.begin(), id.end()) >= 3 && *id.begin() == "mp3d")
    candidates.push_back(scenes_dir / fs::path(*std::next(id.begin())) /
                         id.filename());  // <scan>/<scan>.glb
  if (!id.has_extension()) candidates.push_back(scenes_dir / (scene_id + ".glb"));
  for (const auto& c : candidates)
    if (fs::exists(c)) return c;
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  throw InputError("scene '" + scene_id + "' not found (looked for " + tried + ")");
}

std::string episodeFileName(const std::string& id) { return core::safeFileName(id); }

}  // namespace smartway::nav
