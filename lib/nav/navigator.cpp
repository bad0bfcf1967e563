#include "nav/navigator.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "core/config.h"
#include "nav/turns.h"
#include "sim/scene.h"

namespace smartway::nav {

const char* decisionName(Decision::Kind kind) {
  switch (kind) {
    case Decision::Kind::kMove: return "move";
    case Decision::Kind::kStop: return "stop";
    case Decision::Kind::kBacktrack: return "backtrack";
    case Decision::Kind::kReverse: return "reverse";
  }
  return "?";
}

double clockwiseDegrees(double bearing_rad) {
  double deg = std::fmod(core::radToDeg(bearing_rad), 360.0);
  if (deg < 0) deg += 360.0;
  return deg >= 360.0 - 1e-9 ? 0.0 : deg;
}

int nearestView(double bearing_rad, int views) {
  // (row + 5) // 10 with row = round(bearing / 3 deg) mod 120: half-way goes clockwise.
  double sector = core::radToDeg(bearing_rad) / (360.0 / views);
  const int k = static_cast<int>(std::floor(sector + 0.5 + 1e-9));
  return ((k % views) + views) % views;
}

NavigatorConfig NavigatorConfig::fromConfig(const core::ConfigSection& s) {
  NavigatorConfig c;
  c.type = s.getEnum("type", c.type, kNavigatorTypeNames);
  c.seed = static_cast<uint64_t>(s.getInt("seed", 0, core::Bounds::atLeast(0)));
  c.tagger = TaggerConfig::fromConfig(s.section("tagger"));
  c.style = s.getEnum("style", c.style, kPromptStyleNames);
  c.prompts = s.getString("prompts", std::string("configs/prompts/") + promptStyleName(c.style));
  c.backtrack = s.getEnum("backtrack", c.backtrack, kBacktrackModeNames);
  c.fallback = s.getEnum("fallback", c.fallback, kFallbackNames);
  c.images = s.getBool("images", c.images);
  c.trace_images = s.getBool("trace_images", c.trace_images);
  return c;
}

namespace {

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::string w;
  for (char ch : text + " ") {
    if (std::isalpha(static_cast<unsigned char>(ch))) {
      w += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else if (!w.empty()) {
      out.push_back(w);
      w.clear();
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> instructionLandmarks(const std::string& instruction) {
  // Besides the structure, openings are passed through, not stopped at: no landmark to match.
  static const std::set<std::string> openings{"door", "window", "stairs"};
  std::vector<std::string> out;
  for (const auto& w : words(instruction)) {
    std::string singular = w.size() > 3 && w.back() == 's' ? w.substr(0, w.size() - 1) : w;
    for (const auto& candidate : {w, singular}) {
      const auto& names = sim::categoryNames();
      if (std::find(names.begin(), names.end(), candidate) != names.end() &&
          !sim::isStructureCategory(candidate) && !openings.count(candidate)) {
        out.push_back(candidate);
        break;
      }
    }
  }
  return out;
}

std::string instructionFirstTurn(const std::string& instruction) {
  return firstTurnWord(words(instruction));
}

}  // namespace smartway::nav
