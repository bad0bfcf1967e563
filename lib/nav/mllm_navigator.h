#pragma once
// Layer nav: episodes, the navigation loop, navigators, prompts. Never trains a network or
// writes datasets.
//
// SmartWay's MLLM navigator: each step it builds the history-aware single-expert prompt
// (nav/prompt.h) from the instruction, its previous plan, its history (the action taken per
// step and the objects seen where it led) and the lettered options with images; asks the
// llm::Client; reads the reply (nav/reply_parser.h), re-asking once with the error when it is
// unusable, then falling back (navigator.fallback); keeps the reply's New Planning for the next
// step. Backtrack options return to earlier viewpoints (navigator.backtrack).
// Traces: with a trace folder, `<episode>.jsonl` gets one line per step (prompt text, image
// files, raw replies, parsed action, tokens, cost, latency) and `<episode>/` the images sent.
// LLM failures (llm::LlmError) propagate: the runner's caller records the episode as failed.
//
// Thread safety: one navigator per worker; the shared llm::Client and Tagger are thread-safe.
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nav/navigator.h"
#include "nav/prompt.h"
#include "nav/smartway_prompt.h"

namespace smartway::core {
class JsonlAppender;
}

namespace smartway::nav {

class MllmNavigator : public Navigator {
 public:
  MllmNavigator(NavigatorConfig config, std::shared_ptr<llm::Client> client,
                std::shared_ptr<const Tagger> tagger, std::filesystem::path trace_dir = {});
  ~MllmNavigator() override;

  std::string name() const override { return "mllm"; }
  void beginEpisode(const Episode& episode, const SceneAssets& scene,
                    double success_radius) override;
  /// As beginEpisode, without a simulator (the robot step interface).
  void begin(const std::string& episode_id);
  Decision decide(const Observation& observation) override;
  const Tagger* tagger() const override { return tagger_.get(); }
  CandidateImages candidateImages() const override {
    if (!config_.images) return CandidateImages::kNone;
    return config_.style == PromptStyle::kSmartway ? CandidateImages::kNearestView
                                                   : CandidateImages::kFacing;
  }
  NavigatorStats episodeStats() const override { return stats_; }

  /// The memory carried between steps (plan, history lines, counters) as JSON text, and back:
  /// navigate_step keeps it in its state file. InputError for text that is not such a state.
  std::string saveState() const;
  void restoreState(const std::string& json);
  const std::string& plan() const { return plan_; }
  const std::vector<std::string>& historyLines() const { return history_; }

 private:
  Decision decidePlus(const Observation& observation);
  Decision decideSmartway(const Observation& observation);
  /// Writes the images a step sent beside the trace; returns their file names.
  nlohmann::json traceImages(int step, const std::vector<std::string>& labels,
                             const std::vector<std::vector<uint8_t>>& images);
  /// One request through the client, counted in stats_ and recorded in `replies`.
  std::string ask(const llm::ChatRequest& request, nlohmann::json& replies);
  void writeTrace(const nlohmann::json& trace);

  NavigatorConfig config_;
  std::shared_ptr<llm::Client> client_;
  std::shared_ptr<const Tagger> tagger_;
  PromptTemplates templates_;                 ///< style plus
  std::optional<SmartwayDialogue> smartway_;  ///< style smartway
  std::filesystem::path trace_dir_;
  std::string episode_file_;
  std::unique_ptr<core::JsonlAppender> trace_;  ///< this episode's traces/<episode>.jsonl
  std::string plan_;
  std::vector<std::string> history_;  ///< one line per step taken
  bool describe_pending_ = false;     ///< the last history line waits for "what was seen there"
  NavigatorStats stats_;
};

}  // namespace smartway::nav
