#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// The navigator registry: per navigator type, what it needs of the runner (declared here, once,
// as a function of its config) and how it is made. Runs branch on the needs, never on the type.
// This layer registers the offline navigators (random, oracle, landmark); the MLLM navigator's
// entry is mllm::mllmNavigatorEntry(), and runs/navigators.h holds the registry of all four.
#include <memory>
#include <vector>

#include "nav/navigator.h"

namespace smartway::nav {

struct NavigatorEntry {
  NavigatorType type;
  const char* summary;  ///< one line for the run log
  NavigatorNeeds (*needs)(const NavigatorConfig& config);
  /// A new navigator that keeps `needs` (this entry's needs(config)) as its Navigator::needs().
  std::unique_ptr<Navigator> (*make)(const NavigatorConfig& config, const NavigatorNeeds& needs,
                                     const NavigatorContext& context);
};

class NavigatorRegistry {
 public:
  /// Adds a type; std::logic_error when the registry has it already.
  void add(const NavigatorEntry& entry);
  bool has(NavigatorType type) const;
  /// InputError naming the type and the types registered when it is not among them.
  const NavigatorEntry& at(NavigatorType type) const;
  NavigatorNeeds needs(const NavigatorConfig& config) const {
    return at(config.type).needs(config);
  }
  /// A new navigator (one per worker: navigators keep per-episode state). std::logic_error when
  /// it needs an LLM and `context.llm` is null.
  std::unique_ptr<Navigator> make(const NavigatorConfig& config,
                                  const NavigatorContext& context = {}) const;

 private:
  std::vector<NavigatorEntry> entries_;
};

/// The offline navigators of this layer: random, oracle, landmark.
NavigatorRegistry offlineNavigators();

}  // namespace smartway::nav
