#pragma once
// Layer mllm: the MLLM navigator: prompts, the reply parser, the navigator and its traces.
// Never renders, runs a network or orchestrates a run.
//
// SmartWay's prompt as its released code builds it (`navigator.style: smartway`;
// sxyxs/SmartWay-Code 97af4df: vlnce_baselines/GPT/one_stage_prompt_manager.py (PM),
// vlnce_baselines/GPT/api.py (API), vlnce_baselines/models/Policy_ViewSelection_VLNBERT.py
// (Policy), vlnce_baselines/common/base_il_trainer.py (trainer)). Every rule names its upstream
// line; the words are data, in a template folder (configs/prompts/smartway/ in our words;
// scripts/import_prompts.py writes the authors' exact strings from a checkout of SmartWay-Code):
//   - options in ascending clockwise angle (Policy:275, `batch_output_map[j].nonzero()` walks
//     rows 0..119);
//   - Place ids grow over the episode: each decision takes one id for where the agent stands, then
//     one per candidate, then one for the backtrack pseudo candidate (PM:92-106,
//     `nodes_list[0].append`; the lists reset per episode at trainer:526);
//   - option text `phrases.option` with the direction, the Place id twice and the tags joined " | "
//     (RAM++'s join), no angle or distance (PM:112 `action_text`);
//   - turn words from the counter-clockwise angle (PM:23-40 get_action_concept_backtrack): forward
//     below 30 or from 330 deg, slight left [30, 90), sharp left [90, 150), around [150, 210],
//     sharp right (210, 270), slight right [270, 330); the angle is upstream's float32
//     `2*pi - row/120*2*pi` (Policy:279);
//   - the backtrack option, last, only when the previous step moved and was not a backtrack
//     (PM:81 `last_backtrack != True and last_distance!=0`, its text PM:109-110);
//   - "stop" prepended as option A from the third decision on (PM:157
//     make_action_options_backtrack, `if t >= 2`); before that there is no STOP;
//   - the options printed as a Python list repr (PM:243-245, f-string of a list);
//   - one "Image {place}:" text part before each candidate's image, all images before the text
//     (API:51-101 gpt_infer_back_track); the system prompt a plain string (API:105-107);
//   - `response_format: json_object`, 600 tokens (trainer:457), temperature 0 (API:114);
//   - the reply's "Action" must be exactly an option letter, else index 0: the first candidate
//     before the third decision, STOP after (PM:294-308 parse_json_action); its "New Planning"
//     becomes the next Previous Planning, "no plan" when missing (PM:284-291
//     parse_json_planning). The reply is read as json.loads (trainer:463) reads it
//     (pythonJsonLoads); one that is not JSON takes the same index-0 rule (ours: upstream's
//     json.loads raises and ends the run);
//   - history "step 0: <chosen option's full text>, step 1: ..." (PM:168-184 make_history).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "llm/chat.h"
#include "nav/navigator.h"

namespace smartway::mllm {

/// The words of the smartway style: system.txt (the eight blocks), step.txt (the user text:
/// {{instruction}} {{history}} {{planning}} {{step}} {{options}}) and phrases.txt (`key: value`
/// lines; keys below). A file's one final newline is not part of its text.
struct SmartwayPhrases {
  std::string system, step;
  std::string option;          ///< {{direction}} {{place}} {{tags}}
  std::string stop;            ///< option A from the third decision
  std::string backtrack;       ///< the backtrack pseudo candidate's text
  std::string image_label;     ///< {{place}}: the text part before each image
  std::string first_history;   ///< History at step 0
  std::string first_planning;  ///< Previous Planning at step 0
  std::string no_plan;         ///< a reply without "New Planning"
  std::string history_step;    ///< {{step}} {{action}}; steps joined by ", "
  std::string forward, slight_left, sharp_left, around, sharp_right, slight_right;  ///< turn words
  /// InputError naming the file and the missing key or placeholder.
  static SmartwayPhrases load(const std::filesystem::path& dir);
};

/// Upstream's counter-clockwise angle of a clockwise bearing, in degrees: for a bearing on a
/// heatmap row (a multiple of 3 deg) the float32 value Policy_ViewSelection_VLNBERT.py:279
/// computes, else 360 - the clockwise degrees in [0, 360).
double upstreamCounterClockwiseDeg(double bearing_rad);
/// PM:23-40 get_action_concept_backtrack on that angle (nav::kSmartwayTurns).
std::string smartwayTurn(const SmartwayPhrases& phrases, double bearing_rad);

/// One decision's prompt.
struct SmartwayStep {
  int t = 0;  ///< the decision number (upstream's `step`)
  llm::ChatRequest request;
  std::string text;                  ///< the user text part
  std::vector<std::string> options;  ///< "A. ..." in letter order
  /// Per option: >= 0 candidate index in the observation, kStopOption, kReverseOption.
  std::vector<int> option_target;
  std::vector<int> order;         ///< the observation's candidates in option order
  std::vector<int> image_places;  ///< the Place id of each image sent, in order
  int places_used = 0;            ///< Place ids this decision takes (read() commits them)
  static constexpr int kStopOption = -1, kReverseOption = -2;
};

struct SmartwayOutcome {
  nav::Decision decision;
  int option = -1;     ///< the option taken (index into SmartwayStep::options)
  bool exact = false;  ///< the reply named an option letter exactly
  std::string note;    ///< why the index-0 rule was applied (not JSON, no Action, not a letter)
  std::string thought, plan;
};

/// The per-episode memory of the style: Place ids, history text, previous planning, and whether
/// the last move was a backtrack. Pure: no I/O, so golden tests and the Python transcription
/// test drive it directly.
class SmartwayDialogue {
 public:
  explicit SmartwayDialogue(SmartwayPhrases phrases) : phrases_(std::move(phrases)) { reset(); }
  void reset();

  /// The request for observation `o` (its candidates in any order; `images[i]` is candidate i's
  /// encoded picture or empty). `backtrack_enabled`: navigator.backtrack != off. `last_move_m`:
  /// the distance the previous decision commanded (0 at the start).
  SmartwayStep build(const nav::Observation& o, bool backtrack_enabled, double last_move_m,
                     const std::vector<std::vector<uint8_t>>& images,
                     const std::string& image_mime) const;
  /// Reads a reply to `step` and moves the memory on (Place ids, planning, history).
  SmartwayOutcome read(const SmartwayStep& step, const std::string& reply);

  const std::string& history() const { return history_; }
  const std::string& planning() const { return planning_; }
  int nextPlace() const { return next_place_; }
  /// JSON text of the memory, and back (navigate_step's state file). InputError when malformed.
  std::string save() const;
  void restore(const std::string& json);

 private:
  SmartwayPhrases phrases_;
  std::string history_, planning_;
  int next_place_ = 0;
  bool last_was_backtrack_ = false;
};

}  // namespace smartway::mllm
