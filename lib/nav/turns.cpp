#include "nav/turns.h"

#include <cmath>

#include "core/geometry.h"

namespace smartway::nav {

const char* turnBandWords(const TurnVocabulary& vocabulary, double angle_deg) {
  for (int i = 0; i < vocabulary.band_count; ++i) {
    const TurnBand& band = vocabulary.bands[i];
    if (angle_deg < band.up_to_deg || (band.inclusive && angle_deg == band.up_to_deg))
      return band.words;
  }
  return vocabulary.bands[vocabulary.band_count - 1].words;
}

std::string turnWords(const TurnVocabulary& vocabulary, double bearing_rad) {
  const double deg = core::radToDeg(core::wrapPi(bearing_rad));
  std::string words = turnBandWords(vocabulary, std::abs(deg));
  const auto at = words.find("{side}");
  if (at != std::string::npos) words.replace(at, 6, deg < 0 ? "left" : "right");
  return words;
}

bool turnWordMatches(const std::string& word, double bearing_rad) {
  const double deg = core::radToDeg(bearing_rad), magnitude = std::abs(deg);
  for (const auto& match : kLandmarkTurnWords)
    if (word == match.word)
      return magnitude > match.above_deg && magnitude < match.below_deg &&
             (match.side == 0 || (match.side < 0) == (deg < 0));
  return false;
}

std::string firstTurnWord(const std::vector<std::string>& words) {
  for (const auto& w : words)
    for (const auto& match : kLandmarkTurnWords)
      if (w == match.word) return w;
  return "";
}

}  // namespace smartway::nav
