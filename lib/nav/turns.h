#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// The turn vocabularies: the words the toolkit gives a bearing, one named table per purpose,
// every threshold of every purpose here. They differ on purpose and are never mixed:
//   kPromptTurns       the plus prompt's multi-scale phrase of a candidate's bearing (ours, after
//                      the paper's multi-scale turn words; docs/reference.md section 8)
//   kInstructionTurns  the instruction generator's word for a turn of a path (ours: wider
//                      bands, as people say "turn right" for anything near a right angle)
//   kSmartwayTurns     SmartWay-Code's option words (one_stage_prompt_manager.py:23-40,
//                      get_action_concept_backtrack), on upstream's counter-clockwise angle; the
//                      words themselves are data (configs/prompts/smartway/phrases.txt keys)
//   kLandmarkTurnWords the bearings an instruction's first turn word points at (ours: the
//                      landmark navigator's first step)
#include <cstddef>
#include <string>
#include <vector>

namespace smartway::nav {

/// One band of a vocabulary (a table of them, in order). The first band whose bound holds takes
/// the angle: angle < up_to_deg, or <= when `inclusive`; the last band takes any angle left.
struct TurnBand {
  double up_to_deg;
  bool inclusive;
  const char* words;  ///< "{side}" becomes "left" or "right" (the bearing's sign)
};

inline constexpr double kTurnAnyAngle = 1e9;  ///< the bound of a vocabulary's last band

/// Vocabularies over |bearing| in [0, 180] degrees, the side from the bearing's sign.
inline constexpr TurnBand kPromptTurns[] = {{15, false, "go forward"},
                                            {45, false, "turn slight {side}"},
                                            {75, false, "turn {side}"},
                                            {150, false, "turn sharp {side}"},
                                            {kTurnAnyAngle, false, "turn around"}};
inline constexpr TurnBand kInstructionTurns[] = {{20, false, "straight"},
                                                 {50, false, "slight {side}"},
                                                 {115, false, "{side}"},
                                                 {150, false, "sharp {side}"},
                                                 {kTurnAnyAngle, false, "around"}};
/// Over upstream's counter-clockwise angle in [0, 360] (no side): forward below 30 or from 330
/// deg, slight left [30, 90), sharp left [90, 150), around [150, 210], sharp right (210, 270),
/// slight right [270, 330); the words are phrases.txt keys.
inline constexpr TurnBand kSmartwayTurns[] = {
    {30, false, "forward"},           {90, false, "slight_left"},
    {150, false, "sharp_left"},       {210, true, "around"},
    {270, false, "sharp_right"},      {330, false, "slight_right"},
    {kTurnAnyAngle, false, "forward"}};

/// The band word of an angle in degrees, as the table has it (no side filled in).
const char* turnBandWords(const TurnBand* bands, size_t count, double angle_deg);
template <size_t N>
const char* turnBandWords(const TurnBand (&bands)[N], double angle_deg) {
  return turnBandWords(bands, N, angle_deg);
}
/// The words of a clockwise bearing (radians, wrapped to [-pi, pi]) in a |bearing| vocabulary.
std::string turnWords(const TurnBand* bands, size_t count, double bearing_rad);
template <size_t N>
std::string turnWords(const TurnBand (&bands)[N], double bearing_rad) {
  return turnWords(bands, N, bearing_rad);
}

/// An instruction's turn word and the candidate bearings it points at: above_deg < |bearing| <
/// below_deg, on the side given (0: either).
struct TurnWordMatch {
  const char* word;
  double above_deg, below_deg;
  int side;  ///< -1 left (negative bearing), +1 right, 0 either
};
inline constexpr TurnWordMatch kLandmarkTurnWords[] = {
    {"left", 30, kTurnAnyAngle, -1},
    {"right", 30, kTurnAnyAngle, +1},
    {"straight", -1, 30, 0},
    {"around", 135, kTurnAnyAngle, 0},
};
/// Whether a clockwise bearing (radians) is where `word` (a kLandmarkTurnWords word) points;
/// false for any other word.
bool turnWordMatches(const std::string& word, double bearing_rad);
/// The first word of `words` that kLandmarkTurnWords knows, or "".
std::string firstTurnWord(const std::vector<std::string>& words);

}  // namespace smartway::nav
