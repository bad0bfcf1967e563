#include "runs/navigators.h"

#include "mllm/mllm_navigator.h"

namespace smartway::runs {

const nav::NavigatorRegistry& navigators() {
  static const nav::NavigatorRegistry registry = [] {
    nav::NavigatorRegistry r = nav::offlineNavigators();
    r.add(mllm::mllmNavigatorEntry());
    return r;
  }();
  return registry;
}

RunNavigators setUpNavigators(const nav::NavigatorConfig& config, const llm::ClientConfig& llm,
                              const std::filesystem::path& trace_dir) {
  RunNavigators run;
  run.config = config;
  run.needs = navigators().needs(config);
  if (run.needs.tags) run.tagger = nav::makeTagger(config.tagger);
  if (run.needs.llm) {
    run.context.llm = std::make_shared<llm::Client>(llm);
    run.context.trace_dir = trace_dir;
  }
  return run;
}

}  // namespace smartway::runs
