#include "nav/turns.h"

#include <cmath>

#include "core/geometry.h"

namespace smartway::nav {

const char* turnBandWords(const TurnBand* bands, size_t count, double angle_deg) {
  for (size_t i = 0; i + 1 < count; ++i)
    if (angle_deg < bands[i].up_to_deg || (bands[i].inclusive && angle_deg == bands[i].up_to_deg))
      return bands[i].words;
  return bands[count - 1].words;
}

std::string turnWords(const TurnBand* bands, size_t count, double bearing_rad) {
  const double deg = core::radToDeg(core::wrapPi(bearing_rad));
  std::string words = turnBandWords(bands, count, std::abs(deg));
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
