#pragma once
// Layer mllm: the MLLM navigator: prompts, the reply parser, the navigator and its traces.
// Never renders, runs a network or orchestrates a run.
//
// SmartWay's history-aware single-expert prompt (docs/reference.md section 8, MapGPT's layout): a
// system message with the task, then one user message with the Instruction, the Previous
// Planning, the History and the lettered Action options, one per candidate (its multi-scale
// turn phrase, distance, object tags and image), then Stop, then "Move back to last position in
// an opposite direction". The reply: Thought, New Planning, Action (JSON, schema below).
// The words live in text templates (configs/prompts/<name>/), edited without rebuilding:
//   system.txt  the system message
//   step.txt    the user message; {{instruction}} {{planning}} {{history}} {{step}} {{letters}}
//               and {{options}} (exactly once: where the options and their images go)
//   retry.txt   the follow-up when a reply was unusable; {{error}} {{letters}}
#include <filesystem>
#include <string>
#include <vector>

#include "llm/chat.h"
#include "nav/navigator.h"

namespace smartway::mllm {

/// The multi-scale turn phrase of a bearing (radians, clockwise positive): nav::kPromptTurns.
std::string turnPhrase(double bearing_rad);

struct PromptTemplates {
  std::string system, step, retry;
  /// Reads the three files of `dir`. InputError naming a missing file or placeholder.
  static PromptTemplates load(const std::filesystem::path& dir);
};

/// One lettered choice in the prompt.
struct ActionOption {
  enum class Kind { kMove, kStop, kBacktrack } kind = Kind::kStop;
  int candidate = -1;      ///< kMove: index into the observation's candidates
  int history_index = -1;  ///< kBacktrack: the history step whose start to return to
  std::string text;        ///< what the prompt says after the letter
};

/// The options of a step, in letter order: candidates (at most 20), Stop, then backtracks.
std::vector<ActionOption> actionOptions(const nav::Observation& observation,
                                        nav::BacktrackMode backtrack);
char optionLetter(size_t index);

struct StepPrompt {
  llm::ChatRequest request;
  std::string text;  ///< every text part, images shown as [image: <option letter>]
  std::vector<ActionOption> options;
  std::vector<char> image_letters;  ///< the options whose image was attached, in order
};

/// Builds the request. `images[i]` is candidate i's encoded image (empty: none); at most
/// `max_images` are attached, nearest-ahead candidates first (their order in the prompt stays).
StepPrompt buildStepPrompt(const PromptTemplates& templates, const nav::Observation& observation,
                           const std::string& planning,
                           const std::vector<std::string>& history_lines,
                           std::vector<ActionOption> options,
                           const std::vector<std::vector<uint8_t>>& images,
                           const std::string& image_mime, int max_images);

/// The follow-up message after an unusable reply.
std::string retryText(const PromptTemplates& templates, const std::string& error,
                      size_t option_count);

/// The JSON schema of a reply: {"thought", "new_planning", "action"} strings, all required.
const std::string& replySchema();

/// A template file's text. InputError naming the file when it is missing (both styles' loaders).
std::string readPromptFile(const std::filesystem::path& path);

/// Replaces every {{key}} in `text`. InputError for a {{placeholder}} not in `values`.
std::string fillTemplate(const std::string& text,
                         const std::vector<std::pair<std::string, std::string>>& values,
                         const std::string& source);

}  // namespace smartway::mllm
