#include "mllm/prompt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "nav/turns.h"

namespace smartway::mllm {
using nav::BacktrackMode;
using nav::Observation;
namespace fs = std::filesystem;
namespace {
constexpr const char* kOptionsMark = "\x01options\x01";
}

std::string turnPhrase(double bearing_rad) {
  return nav::turnWords(nav::kPromptTurns, bearing_rad);
}

char optionLetter(size_t index) { return static_cast<char>('A' + index); }

std::string fillTemplate(const std::string& text,
                         const std::vector<std::pair<std::string, std::string>>& values,
                         const std::string& source) {
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = text.find("{{", pos);
    if (open == std::string::npos) break;
    const size_t close = text.find("}}", open);
    if (close == std::string::npos) break;
    const std::string key = text.substr(open + 2, close - open - 2);
    const auto it =
        std::find_if(values.begin(), values.end(), [&](const auto& kv) { return kv.first == key; });
    if (it == values.end())
      throw core::InputError(source + ": unknown placeholder {{" + key + "}}");
    out += text.substr(pos, open - pos) + it->second;
    pos = close + 2;
  }
  return out + text.substr(pos);
}

std::string readPromptFile(const fs::path& p) {
  if (!fs::is_regular_file(p))
    throw core::InputError("prompt template " + p.string() +
                           " is missing (navigator.prompts names the folder)");
  return core::readFile(p);
}

PromptTemplates PromptTemplates::load(const fs::path& dir) {
  PromptTemplates t{readPromptFile(dir / "system.txt"), readPromptFile(dir / "step.txt"),
                    readPromptFile(dir / "retry.txt")};
  const auto first = t.step.find("{{options}}");
  if (first == std::string::npos || t.step.find("{{options}}", first + 1) != std::string::npos)
    throw core::InputError((dir / "step.txt").string() + " must hold {{options}} exactly once");
  // Unknown placeholders fail at load, not at the first step.
  fillTemplate(t.step,
               {{"instruction", ""},
                {"planning", ""},
                {"history", ""},
                {"step", ""},
                {"letters", ""},
                {"options", ""}},
               (dir / "step.txt").string());
  fillTemplate(t.retry, {{"error", ""}, {"letters", ""}}, (dir / "retry.txt").string());
  fillTemplate(t.system, {}, (dir / "system.txt").string());
  return t;
}

std::vector<ActionOption> actionOptions(const Observation& o, BacktrackMode backtrack) {
  std::vector<ActionOption> out;
  const size_t n = std::min<size_t>(o.candidates.size(), 20);
  char buf[256];
  for (size_t i = 0; i < n; ++i) {
    const auto& c = o.candidates[i];
    std::snprintf(buf, sizeof buf, "%s (%.0f deg), %.2f m", turnPhrase(c.bearing_rad).c_str(),
                  std::abs(core::radToDeg(core::wrapPi(c.bearing_rad))), c.distance_m);
    std::string text = buf;
    if (!c.tags.empty()) {
      text += "; objects: ";
      for (size_t k = 0; k < c.tags.size(); ++k) text += (k ? ", " : "") + c.tags[k];
    }
    out.push_back({ActionOption::Kind::kMove, static_cast<int>(i), -1, text});
  }
  if (o.stop_allowed) out.push_back({ActionOption::Kind::kStop, -1, -1, "Stop"});
  if (backtrack != BacktrackMode::kOff && !o.history.empty()) {
    const int last = static_cast<int>(o.history.size()) - 1;
    out.push_back({ActionOption::Kind::kBacktrack, -1, last,
                   "Move back to last position in an opposite direction"});
    if (backtrack == BacktrackMode::kAny)
      for (int k = last - 1; k >= 0 && out.size() < 26; --k) {
        std::snprintf(buf, sizeof buf, "Move back to place %d (where step %d began)", k + 1, k + 1);
        out.push_back({ActionOption::Kind::kBacktrack, -1, k, buf});
      }
  }
  return out;
}

StepPrompt buildStepPrompt(const PromptTemplates& t, const Observation& o,
                           const std::string& planning,
                           const std::vector<std::string>& history_lines,
                           std::vector<ActionOption> options,
                           const std::vector<std::vector<uint8_t>>& images,
                           const std::string& image_mime, int max_images) {
  StepPrompt p;
  p.options = std::move(options);
  // Which candidates get their picture: the ones most nearly ahead, up to max_images.
  std::vector<int> order;
  for (const auto& opt : p.options)
    if (opt.kind == ActionOption::Kind::kMove &&
        static_cast<size_t>(opt.candidate) < images.size() &&
        !images[static_cast<size_t>(opt.candidate)].empty())
      order.push_back(opt.candidate);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(o.candidates[static_cast<size_t>(a)].bearing_rad) <
           std::abs(o.candidates[static_cast<size_t>(b)].bearing_rad);
  });
  if (static_cast<int>(order.size()) > max_images)
    order.resize(static_cast<size_t>(std::max(0, max_images)));

  std::string history;
  for (const auto& line : history_lines) history += line + "\n";
  if (history.empty()) history = "(none: this is the first step)\n";
  std::string letters;
  for (size_t i = 0; i < p.options.size(); ++i)
    letters += std::string(i ? ", " : "") + optionLetter(i);
  const std::vector<std::pair<std::string, std::string>> values{
      {"instruction", o.instruction}, {"planning", planning.empty() ? "(none yet)" : planning},
      {"history", history},           {"step", std::to_string(o.step + 1)},
      {"letters", letters},           {"options", kOptionsMark}};
  const std::string filled = fillTemplate(t.step, values, "step.txt");
  const size_t at = filled.find(kOptionsMark);  // a mark no instruction text can hold

  llm::Message user{"user", {}};
  std::string pending = filled.substr(0, at);
  auto flushText = [&] {
    if (!pending.empty()) user.content.push_back(llm::ContentPart::ofText(pending));
    p.text += pending;
    pending.clear();
  };
  for (size_t i = 0; i < p.options.size(); ++i) {
    const auto& opt = p.options[i];
    pending += std::string(1, optionLetter(i)) + ". " + opt.text + "\n";
    if (opt.kind == ActionOption::Kind::kMove &&
        std::find(order.begin(), order.end(), opt.candidate) != order.end()) {
      flushText();
      user.content.push_back(
          llm::ContentPart::ofImage(images[static_cast<size_t>(opt.candidate)], image_mime));
      p.text += std::string("[image: ") + optionLetter(i) + "]\n";
      p.image_letters.push_back(optionLetter(i));
    }
  }
  pending += filled.substr(at + std::string(kOptionsMark).size());
  flushText();
  p.request.messages.push_back({"system", {llm::ContentPart::ofText(t.system)}});
  p.request.messages.push_back(std::move(user));
  p.request.json_schema = replySchema();
  p.request.schema_name = "navigation_step";
  p.text = t.system + "\n\n" + p.text;
  return p;
}

std::string retryText(const PromptTemplates& t, const std::string& error, size_t option_count) {
  std::string letters;
  for (size_t i = 0; i < option_count; ++i) letters += std::string(i ? ", " : "") + optionLetter(i);
  return fillTemplate(t.retry, {{"error", error}, {"letters", letters}}, "retry.txt");
}

const std::string& replySchema() {
  static const std::string schema =
      R"({"type":"object","properties":{"thought":{"type":"string"},"new_planning":{"type":"string"},)"
      R"("action":{"type":"string"}},"required":["thought","new_planning","action"],"additionalProperties":false})";
  return schema;
}

}  // namespace smartway::mllm
