#pragma once
// Layer runs: run orchestration: eval_vln, the robot step, the run's navigators. Never trains
// a network or writes datasets.
//
// The run's navigators: the registry of every navigator type (the offline ones of
// nav/navigator_registry.h and the MLLM navigator), and the one place a run makes what its
// navigators share: the tagger (a tagging model loads once) when the type needs tags, the LLM
// client when it needs one.
#include <filesystem>
#include <memory>

#include "llm/client.h"
#include "nav/navigator_registry.h"
#include "nav/tagger.h"

namespace smartway::runs {

/// Random, oracle, landmark and mllm.
const nav::NavigatorRegistry& navigators();

/// What one run's navigators share, made once by setUpNavigators.
struct RunNavigators {
  nav::NavigatorConfig config;
  nav::NavigatorNeeds needs;                  ///< navigators().needs(config)
  std::shared_ptr<const nav::Tagger> tagger;  ///< needs.tags: the run's one tagger, else null
  nav::NavigatorContext context;              ///< needs.llm: the run's one client
  /// A new navigator of the run (one per worker).
  std::unique_ptr<nav::Navigator> make() const { return navigators().make(config, context); }
};

/// `llm` is read only when the type needs an LLM; `trace_dir` is where its traces go ("" =
/// none). InputError for a tagger that cannot be made (a missing model file, ...).
RunNavigators setUpNavigators(const nav::NavigatorConfig& config, const llm::ClientConfig& llm,
                              const std::filesystem::path& trace_dir = {});

}  // namespace smartway::runs
