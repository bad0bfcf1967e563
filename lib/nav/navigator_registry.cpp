#include "nav/navigator_registry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/hash.h"
#include "nav/episode.h"
#include "nav/scene_assets.h"
#include "nav/turns.h"
#include "sim/navmesh.h"

namespace smartway::nav {

void NavigatorRegistry::add(const NavigatorEntry& entry) {
  if (has(entry.type))
    throw std::logic_error(std::string("NavigatorRegistry: ") + navigatorTypeName(entry.type) +
                           " is registered twice");
  entries_.push_back(entry);
}

bool NavigatorRegistry::has(NavigatorType type) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const NavigatorEntry& e) { return e.type == type; });
}

const NavigatorEntry& NavigatorRegistry::at(NavigatorType type) const {
  for (const auto& e : entries_)
    if (e.type == type) return e;
  std::string known;
  for (const auto& e : entries_)
    known += std::string(known.empty() ? "" : ", ") + navigatorTypeName(e.type);
  throw core::InputError(std::string("navigator.type ") + navigatorTypeName(type) +
                         " is not available here (registered: " + known + ")");
}

std::unique_ptr<Navigator> NavigatorRegistry::make(const NavigatorConfig& config,
                                                   const NavigatorContext& context) const {
  const NavigatorEntry& entry = at(config.type);
  const NavigatorNeeds needs = entry.needs(config);
  if (needs.llm && !context.llm)
    throw std::logic_error(std::string("NavigatorRegistry::make: the ") +
                           navigatorTypeName(config.type) + " navigator needs an llm::Client");
  return entry.make(config, needs, context);
}

namespace {

class RandomNavigator : public Navigator {
 public:
  RandomNavigator(uint64_t seed, const NavigatorNeeds& needs) : Navigator(needs), seed_(seed) {}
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
  explicit OracleNavigator(const NavigatorNeeds& needs) : Navigator(needs) {}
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
  explicit LandmarkNavigator(const NavigatorNeeds& needs) : Navigator(needs) {}
  std::string name() const override { return "landmark"; }
  void beginEpisode(const Episode& episode, const SceneAssets&, double) override {
    landmarks_ = instructionLandmarks(episode.instruction);
    turn_ = instructionFirstTurn(episode.instruction);
    next_ = 0;
    reached_last_ = false;
  }
  Decision decide(const Observation& o) override {
    if ((reached_last_ && o.stop_allowed) || o.candidates.empty())
      return {Decision::Kind::kStop, -1};
    int best = 0;
    double best_score = -1e9;
    for (size_t i = 0; i < o.candidates.size(); ++i) {
      const auto& c = o.candidates[i];
      double score = 0.1 * c.distance_m;  // all else equal, cover ground
      for (size_t k = next_; k < landmarks_.size(); ++k)
        if (std::find(c.tags.begin(), c.tags.end(), landmarks_[k]) != c.tags.end())
          score += k == next_ ? 2.0 : 1.0;
      if (o.step == 0) {
        if (turnWordMatches(turn_, c.bearing_rad)) score += 1.5;
      } else if (std::abs(core::radToDeg(c.bearing_rad)) > 150) {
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
  std::vector<std::string> landmarks_;
  std::string turn_;
  size_t next_ = 0;
  bool reached_last_ = false;
};

}  // namespace

NavigatorRegistry offlineNavigators() {
  NavigatorRegistry registry;
  registry.add({NavigatorType::kRandom, "a seeded uniform choice among the candidates and STOP",
                [](const NavigatorConfig&) { return NavigatorNeeds{}; },
                [](const NavigatorConfig& c, const NavigatorNeeds& needs,
                   const NavigatorContext&) -> std::unique_ptr<Navigator> {
                  return std::make_unique<RandomNavigator>(c.seed, needs);
                }});
  registry.add({NavigatorType::kOracle, "the candidate nearest the goal (an upper bound)",
                [](const NavigatorConfig&) {
                  NavigatorNeeds needs;
                  needs.simulator = true;  // the goal and the navmesh's geodesics
                  return needs;
                },
                [](const NavigatorConfig&, const NavigatorNeeds& needs,
                   const NavigatorContext&) -> std::unique_ptr<Navigator> {
                  return std::make_unique<OracleNavigator>(needs);
                }});
  registry.add({NavigatorType::kLandmark,
                "the offline text heuristic: instruction words against candidate tags",
                [](const NavigatorConfig&) {
                  NavigatorNeeds needs;
                  needs.tags = true;
                  return needs;
                },
                [](const NavigatorConfig&, const NavigatorNeeds& needs,
                   const NavigatorContext&) -> std::unique_ptr<Navigator> {
                  return std::make_unique<LandmarkNavigator>(needs);
                }});
  return registry;
}

}  // namespace smartway::nav
