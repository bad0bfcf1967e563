#pragma once
// Layer mllm: the MLLM navigator: prompts, the reply parser, the navigator and its traces.
// Never renders, runs a network or orchestrates a run.
//
// SmartWay's MLLM navigator: each step it builds the history-aware single-expert prompt
// (mllm/prompt.h) from the instruction, its previous plan, its history (the action taken per
// step and the objects seen where it led) and the lettered options with images; asks the
// llm::Client; reads the reply (mllm/reply_parser.h), re-asking once with the error when it is
// unusable, then falling back (navigator.fallback); keeps the reply's New Planning for the next
// step. Backtrack options return to earlier viewpoints (navigator.backtrack).
// Traces: with a trace folder, `<episode>.jsonl` gets one line per step (prompt text, image
// files, raw replies, parsed action, tokens, cost, latency) and `<episode>/` the images sent.
// LLM failures (llm::LlmError) propagate: the runner's caller records the episode as failed.
//
// Thread safety: one navigator per worker; the shared llm::Client and Tagger are thread-safe.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eval/records.h"
#include "nav/navigator.h"
#include "nav/navigator_registry.h"
#include "mllm/prompt.h"
#include "mllm/smartway_prompt.h"

namespace smartway::core {
class JsonlAppender;
}

namespace smartway::mllm {

class MllmNavigator : public nav::Navigator {
 public:
  /// Its needs are mllmNavigatorNeeds(config), as its registry entry declares them.
  MllmNavigator(nav::NavigatorConfig config, std::shared_ptr<llm::Client> client,
                std::filesystem::path trace_dir = {});
  ~MllmNavigator() override;

  std::string name() const override { return "mllm"; }
  void beginEpisode(const nav::Episode& episode, const nav::SceneAssets& scene,
                    double success_radius) override;
  /// As beginEpisode, without a simulator (the robot step interface).
  void begin(const std::string& episode_id);
  nav::Decision decide(const nav::Observation& observation) override;
  nav::NavigatorStats episodeStats() const override { return stats_; }

  /// The memory carried between steps (plan, history lines, counters) as JSON text, and back:
  /// navigate_step keeps it in its state file. InputError for text that is not such a state.
  std::string saveState() const;
  void restoreState(const std::string& json);
  const std::string& plan() const { return plan_; }
  const std::vector<std::string>& historyLines() const { return history_; }

 private:
  nav::Decision decidePlus(const nav::Observation& observation);
  nav::Decision decideSmartway(const nav::Observation& observation);
  /// Writes the images a step sent beside the trace; returns their file names.
  std::vector<std::string> traceImages(int step, const std::vector<std::string>& labels,
                                       const std::vector<std::vector<uint8_t>>& images);
  /// One request through the client, counted in stats_ and recorded in `replies`.
  std::string ask(const llm::ChatRequest& request, std::vector<eval::TraceReply>& replies);
  void writeTrace(const eval::TraceRecord& trace);

  nav::NavigatorConfig config_;
  std::shared_ptr<llm::Client> client_;
  PromptTemplates templates_;                 ///< style plus
  std::optional<SmartwayDialogue> smartway_;  ///< style smartway
  std::filesystem::path trace_dir_;
  std::string episode_file_;
  std::unique_ptr<core::JsonlAppender> trace_;  ///< this episode's traces/<episode>.jsonl
  std::string plan_;
  std::vector<std::string> history_;  ///< one line per step taken
  bool describe_pending_ = false;     ///< the last history line waits for "what was seen there"
  nav::NavigatorStats stats_;
};

/// What the MLLM navigator needs: tags, history and an LLM always; candidate images unless
/// `navigator.images: false`, the nearest fixed view's for style smartway (upstream's
/// `img_idxes`), a render facing each candidate for plus.
nav::NavigatorNeeds mllmNavigatorNeeds(const nav::NavigatorConfig& config);
/// This navigator's registry entry (runs/navigators.h registers it).
nav::NavigatorEntry mllmNavigatorEntry();

}  // namespace smartway::mllm
