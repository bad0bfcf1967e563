#include "nav/navigator.h"

#include <limits>

#include "core/config.h"
#include "core/hash.h"
#include "nav/episode.h"
#include "nav/scene_assets.h"

namespace smartway::nav {

NavigatorConfig NavigatorConfig::fromConfig(const core::ConfigSection& s) {
  NavigatorConfig c;
  c.type = s.getChoice("type", c.type, {"random", "oracle"});
  c.seed = static_cast<uint64_t>(s.getInt("seed", 0, core::Bounds::atLeast(0)));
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
    const int pick = std::uniform_int_distribution<int>(0, n)(rng_);  // n = STOP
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
  void beginEpisode(const Episode& episode, const SceneAssets& scene, double success_radius) override {
    goal_ = episode.goal;
    navmesh_ = scene.navmesh.get();
    radius_ = success_radius;
  }
  Decision decide(const Observation& o) override {
    if (navmesh_->geodesicDistance(o.position, goal_) < radius_) return {Decision::Kind::kStop, -1};
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < o.candidates.size(); ++i) {
      const auto snapped = navmesh_->snap(o.candidates[i].position);
      const double d = snapped ? navmesh_->geodesicDistance(*snapped, goal_) : std::numeric_limits<double>::infinity();
      if (d < best_d) best_d = d, best = static_cast<int>(i);
    }
    if (best < 0) return {Decision::Kind::kStop, -1};
    return {Decision::Kind::kMove, best};
  }

 private:
  core::Vec3 goal_;
  const sim::NavMesh* navmesh_ = nullptr;
  double radius_ = 3.0;
};

}  // namespace

std::unique_ptr<Navigator> makeNavigator(const NavigatorConfig& c) {
  if (c.type == "random") return std::make_unique<RandomNavigator>(c.seed);
  return std::make_unique<OracleNavigator>();
}

}  // namespace smartway::nav
