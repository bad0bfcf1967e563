#include "nav/navigator.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "core/config.h"
#include "core/hash.h"
#include "nav/episode.h"
#include "nav/mllm_navigator.h"
#include "nav/scene_assets.h"
#include "sim/scene.h"

namespace smartway::nav {

const char* decisionName(Decision::Kind kind) {
  switch (kind) {
    case Decision::Kind::kMove: return "move";
    case Decision::Kind::kStop: return "stop";
    case Decision::Kind::kBacktrack: return "backtrack";
    case Decision::Kind::kReverse: return "reverse";
  }
  return "?";
}

double clockwiseDegrees(double bearing_rad) {
  double deg = std::fmod(core::radToDeg(bearing_rad), 360.0);
  if (deg < 0) deg += 360.0;
  return deg >= 360.0 - 1e-9 ? 0.0 : deg;
}

int nearestView(double bearing_rad, int views) {
  // (row + 5) // 10 with row = round(bearing / 3 deg) mod 120: half-way goes clockwise.
  double sector = core::radToDeg(bearing_rad) / (360.0 / views);
  const int k = static_cast<int>(std::floor(sector + 0.5 + 1e-9));
  return ((k % views) + views) % views;
}

NavigatorStats& NavigatorStats::operator+=(const NavigatorStats& o) {
  llm_calls += o.llm_calls;
  cache_hits += o.cache_hits;
  reasks += o.reasks;
  fallbacks += o.fallbacks;
  backtracks += o.backtracks;
  prompt_tokens += o.prompt_tokens;
  completion_tokens += o.completion_tokens;
  cost_usd += o.cost_usd;
  llm_seconds += o.llm_seconds;
  return *this;
}

void to_json(nlohmann::json& j, const NavigatorStats& s) {
  j = {{"llm_calls", s.llm_calls},
       {"cache_hits", s.cache_hits},
       {"reasks", s.reasks},
       {"fallbacks", s.fallbacks},
       {"backtracks", s.backtracks},
       {"prompt_tokens", s.prompt_tokens},
       {"completion_tokens", s.completion_tokens},
       {"cost_usd", s.cost_usd},
       {"llm_seconds", s.llm_seconds}};
}

void from_json(const nlohmann::json& j, NavigatorStats& s) {
  s = {};
  if (j.is_null()) return;  // a record of a run before navigator stats
  s.llm_calls = j.value("llm_calls", s.llm_calls);
  s.cache_hits = j.value("cache_hits", s.cache_hits);
  s.reasks = j.value("reasks", s.reasks);
  s.fallbacks = j.value("fallbacks", s.fallbacks);
  s.backtracks = j.value("backtracks", s.backtracks);
  s.prompt_tokens = j.value("prompt_tokens", s.prompt_tokens);
  s.completion_tokens = j.value("completion_tokens", s.completion_tokens);
  s.cost_usd = j.value("cost_usd", s.cost_usd);
  s.llm_seconds = j.value("llm_seconds", s.llm_seconds);
}

NavigatorConfig NavigatorConfig::fromConfig(const core::ConfigSection& s) {
  NavigatorConfig c;
  c.type = s.getEnum("type", c.type, kNavigatorTypeNames);
  c.seed = static_cast<uint64_t>(s.getInt("seed", 0, core::Bounds::atLeast(0)));
  c.tagger = TaggerConfig::fromConfig(s.section("tagger"));
  c.style = s.getEnum("style", c.style, kPromptStyleNames);
  c.prompts = s.getString("prompts", std::string("configs/prompts/") + promptStyleName(c.style));
  c.backtrack = s.getEnum("backtrack", c.backtrack, kBacktrackModeNames);
  c.fallback = s.getEnum("fallback", c.fallback, kFallbackNames);
  c.images = s.getBool("images", c.images);
  c.trace_images = s.getBool("trace_images", c.trace_images);
  return c;
}

namespace {

class RandomNavigator : public Navigator {
 public:
  explicit RandomNavigator(uint64_t seed) : seed_(seed) {}
  std::string name() const override { return "random"; }
  void beginEpisode(const Episode& episode, const SceneAssets&, double) override {
    // Seeded by the episode, so results do not depend on which worker runs it.
    rng_.seed(core::Fnv1a64().add(episode.id).value() ^ seed_);
  }
  Decision decide(const Observation& o) override {
    const int n = static_cast<int>(o.candidates.size());
    const int pick =
        std::uniform_int_distribution<int>(0, o.stop_allowed ? n : n - 1)(rng_);  // n = STOP
    if (pick == n) return {Decision::Kind::kStop, -1};
    return {Decision::Kind::kMove, pick};
  }

 private:
  uint64_t seed_;
  std::mt19937_64 rng_;
};

class OracleNavigator : public Navigator {
 public:
  std::string name() const override { return "oracle"; }
  void beginEpisode(const Episode& episode, const SceneAssets& scene,
                    double success_radius) override {
    goal_ = episode.goal;
    navmesh_ = scene.navmesh.get();
    radius_ = success_radius;
  }
  Decision decide(const Observation& o) override {
    if (o.stop_allowed && navmesh_->geodesicDistance(o.position, goal_) < radius_)
      return {Decision::Kind::kStop, -1};
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < o.candidates.size(); ++i) {
      const auto snapped = navmesh_->snap(o.candidates[i].position);
      const double d = snapped ? navmesh_->geodesicDistance(*snapped, goal_)
                               : std::numeric_limits<double>::infinity();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) return {Decision::Kind::kStop, -1};
    return {Decision::Kind::kMove, best};
  }

 private:
  core::Vec3 goal_;
  const sim::NavMesh* navmesh_ = nullptr;
  double radius_ = 3.0;
};

// The offline instruction follower. It never backtracks: a rule of ours that returned after two
// moves without a remaining landmark cost SR everywhere it was tried (robot protocol 28 -> 12,
// opennav 30 -> 25), so Table IV's backtracking row needs the MLLM navigator.
class LandmarkNavigator : public Navigator {
 public:
  explicit LandmarkNavigator(std::shared_ptr<const Tagger> tagger) : tagger_(std::move(tagger)) {}
  std::string name() const override { return "landmark"; }
  const Tagger* tagger() const override { return tagger_.get(); }
  void beginEpisode(const Episode& episode, const SceneAssets&, double) override {
    landmarks_ = instructionLandmarks(episode.instruction);
    turn_ = instructionFirstTurn(episode.instruction);
    next_ = 0;
    reached_last_ = false;
  }
  Decision decide(const Observation& o) override {
    if ((reached_last_ && o.stop_allowed) || o.candidates.empty())
      return {Decision::Kind::kStop, -1};
    const double deg = 180.0 / core::kPi;
    int best = 0;
    double best_score = -1e9;
    for (size_t i = 0; i < o.candidates.size(); ++i) {
      const auto& c = o.candidates[i];
      double score = 0.1 * c.distance_m;  // all else equal, cover ground
      for (size_t k = next_; k < landmarks_.size(); ++k)
        if (std::find(c.tags.begin(), c.tags.end(), landmarks_[k]) != c.tags.end())
          score += k == next_ ? 2.0 : 1.0;
      const double b = c.bearing_rad * deg;
      if (o.step == 0) {
        if ((turn_ == "left" && b < -30) || (turn_ == "right" && b > 30) ||
            (turn_ == "straight" && std::abs(b) < 30) || (turn_ == "around" && std::abs(b) > 135))
          score += 1.5;
      } else if (std::abs(b) > 150) {
        score -= 1.0;  // do not walk back where we came from
      }
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(i);
      }
    }
    // Advance past the landmarks the chosen view shows; STOP next step after the last one.
    const auto& tags = o.candidates[static_cast<size_t>(best)].tags;
    while (next_ < landmarks_.size() &&
           std::find(tags.begin(), tags.end(), landmarks_[next_]) != tags.end())
      ++next_;
    reached_last_ = !landmarks_.empty() && next_ == landmarks_.size();
    return {Decision::Kind::kMove, best};
  }

 private:
  std::shared_ptr<const Tagger> tagger_;
  std::vector<std::string> landmarks_;
  std::string turn_;
  size_t next_ = 0;
  bool reached_last_ = false;
};

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::string w;
  for (char ch : text + " ") {
    if (std::isalpha(static_cast<unsigned char>(ch))) {
      w += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else if (!w.empty()) {
      out.push_back(w);
      w.clear();
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> instructionLandmarks(const std::string& instruction) {
  // Besides the structure, openings are passed through, not stopped at: no landmark to match.
  static const std::set<std::string> openings{"door", "window", "stairs"};
  std::vector<std::string> out;
  for (const auto& w : words(instruction)) {
    std::string singular = w.size() > 3 && w.back() == 's' ? w.substr(0, w.size() - 1) : w;
    for (const auto& candidate : {w, singular}) {
      const auto& names = sim::categoryNames();
      if (std::find(names.begin(), names.end(), candidate) != names.end() &&
          !sim::isStructureCategory(candidate) && !openings.count(candidate)) {
        out.push_back(candidate);
        break;
      }
    }
  }
  return out;
}

std::string instructionFirstTurn(const std::string& instruction) {
  for (const auto& w : words(instruction))
    if (w == "left" || w == "right" || w == "around" || w == "straight") return w;
  return "";
}

std::unique_ptr<Navigator> makeNavigator(const NavigatorConfig& c,
                                         const NavigatorContext& context) {
  const auto tagger = [&] {
    return context.tagger ? context.tagger : std::shared_ptr<const Tagger>(makeTagger(c.tagger));
  };
  switch (c.type) {
    case NavigatorType::kRandom: return std::make_unique<RandomNavigator>(c.seed);
    case NavigatorType::kOracle: return std::make_unique<OracleNavigator>();
    case NavigatorType::kMllm:
      if (!context.llm)
        throw std::logic_error("makeNavigator: the mllm navigator needs an llm::Client");
      return std::make_unique<MllmNavigator>(c, context.llm, tagger(), context.trace_dir);
    case NavigatorType::kLandmark: break;
  }
  return std::make_unique<LandmarkNavigator>(tagger());
}

}  // namespace smartway::nav
