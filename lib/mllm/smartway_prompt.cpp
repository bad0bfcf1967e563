#include "mllm/smartway_prompt.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/json_io.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "mllm/prompt.h"
#include "mllm/python_repr.h"
#include "nav/turns.h"

namespace smartway::mllm {
using nav::clockwiseDegrees;
using nav::Decision;
using nav::Observation;
namespace fs = std::filesystem;

namespace {
std::string withoutFinalNewline(std::string s) {
  if (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

std::string readTemplate(const fs::path& p) { return withoutFinalNewline(readPromptFile(p)); }
}  // namespace

SmartwayPhrases SmartwayPhrases::load(const fs::path& dir) {
  SmartwayPhrases p;
  p.system = readTemplate(dir / "system.txt");
  p.step = readTemplate(dir / "step.txt");
  const fs::path phrases_file = dir / "phrases.txt";
  std::map<std::string, std::string> kv;
  const std::string text = readTemplate(phrases_file);
  size_t pos = 0;
  for (int line_no = 1; pos <= text.size(); ++line_no) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const size_t colon = line.find(": ");
    if (colon == std::string::npos)
      throw core::InputError(phrases_file.string() + ":" + std::to_string(line_no) +
                             ": expected `key: value`");
    kv[line.substr(0, colon)] = line.substr(colon + 2);
  }
  auto take = [&](const char* key, std::string& into) {
    const auto it = kv.find(key);
    if (it == kv.end()) throw core::InputError(phrases_file.string() + ": no `" + key + ":` line");
    into = it->second;
    kv.erase(it);
  };
  take("option", p.option);
  take("stop", p.stop);
  take("backtrack", p.backtrack);
  take("image_label", p.image_label);
  take("first_history", p.first_history);
  take("first_planning", p.first_planning);
  take("no_plan", p.no_plan);
  take("history_step", p.history_step);
  take("forward", p.forward);
  take("slight_left", p.slight_left);
  take("sharp_left", p.sharp_left);
  take("around", p.around);
  take("sharp_right", p.sharp_right);
  take("slight_right", p.slight_right);
  if (!kv.empty())
    throw core::InputError(phrases_file.string() + ": unknown key `" + kv.begin()->first + "`");
  // Unknown placeholders fail at load, not at the first step.
  fillTemplate(
      p.step,
      {{"instruction", ""}, {"history", ""}, {"planning", ""}, {"step", ""}, {"options", ""}},
      (dir / "step.txt").string());
  fillTemplate(p.system, {}, (dir / "system.txt").string());
  fillTemplate(p.option, {{"direction", ""}, {"place", ""}, {"tags", ""}},
               phrases_file.string() + " option");
  fillTemplate(p.image_label, {{"place", ""}}, phrases_file.string() + " image_label");
  fillTemplate(p.history_step, {{"step", ""}, {"action", ""}},
               phrases_file.string() + " history_step");
  return p;
}

namespace {
// The heatmap row of a bearing on the 3-degree grid, or -1.
int rowOf(double bearing_rad) {
  const double deg = clockwiseDegrees(bearing_rad);
  const double row = std::round(deg / 3.0);
  if (std::abs(row * 3.0 - deg) > 1e-6) return -1;
  return static_cast<int>(row) % 120;
}
}  // namespace

double upstreamCounterClockwiseDeg(double bearing_rad) {
  const int row = rowOf(bearing_rad);
  if (row >= 0) {
    // torch float32: angle_idxes.float() / 120 * 2 * math.pi, then 2*math.pi minus it; tolist()
    // and math.degrees in double. One operation per statement keeps each rounding in float.
    float a = static_cast<float>(row);
    a = a / 120.0f;
    a = a * 2.0f;
    a = a * static_cast<float>(M_PI);
    const float ccw = static_cast<float>(2 * M_PI) - a;
    return static_cast<double>(ccw) * (180.0 / M_PI);
  }
  const double deg = clockwiseDegrees(bearing_rad);
  return deg == 0 ? 360.0 : 360.0 - deg;
}

std::string smartwayTurn(const SmartwayPhrases& p, double bearing_rad) {
  const std::string key =
      nav::turnBandWords(nav::kSmartwayTurns, upstreamCounterClockwiseDeg(bearing_rad));
  const std::pair<const char*, const std::string*> words[] = {
      {"forward", &p.forward}, {"slight_left", &p.slight_left}, {"sharp_left", &p.sharp_left},
      {"around", &p.around},   {"sharp_right", &p.sharp_right}, {"slight_right", &p.slight_right}};
  for (const auto& [name, text] : words)
    if (key == name) return *text;
  throw std::logic_error("smartwayTurn: nav::kSmartwayTurns names no phrase " + key);
}

void SmartwayDialogue::reset() {
  history_.clear();
  planning_ = phrases_.first_planning;
  next_place_ = 0;
  last_was_backtrack_ = false;
}

SmartwayStep SmartwayDialogue::build(const Observation& o, bool backtrack_enabled,
                                     double last_move_m,
                                     const std::vector<std::vector<uint8_t>>& images,
                                     const std::string& image_mime) const {
  SmartwayStep s;
  s.t = o.step;
  // Candidates as `batch_output_map.nonzero()` lists them: ascending clockwise angle (heatmap row),
  // then ascending distance (column) within a row.
  std::vector<int> order(o.candidates.size());
  std::iota(order.begin(), order.end(), 0);
  auto clockwise = [&](int i) {
    return clockwiseDegrees(o.candidates[static_cast<size_t>(i)].bearing_rad);
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const double da = clockwise(a), db = clockwise(b);
    if (std::abs(da - db) > 1e-6) return da < db;
    return o.candidates[static_cast<size_t>(a)].distance_m <
           o.candidates[static_cast<size_t>(b)].distance_m;
  });

  s.order = order;
  int place = next_place_ + 1;  // next_place_ is where the agent stands
  std::vector<std::string> prompts;
  std::vector<int> targets;
  std::vector<int> places;
  for (int i : order) {
    const auto& c = o.candidates[static_cast<size_t>(i)];
    std::string tags;
    for (size_t k = 0; k < c.tags.size(); ++k) tags += (k ? " | " : "") + c.tags[k];
    prompts.push_back(fillTemplate(phrases_.option,
                                   {{"direction", smartwayTurn(phrases_, c.bearing_rad)},
                                    {"place", std::to_string(place)},
                                    {"tags", tags}},
                                   "phrases.txt option"));
    targets.push_back(i);
    places.push_back(place++);
  }
  if (backtrack_enabled && !last_was_backtrack_ && last_move_m != 0 && o.step != 0) {
    prompts.push_back(phrases_.backtrack);
    targets.push_back(SmartwayStep::kReverseOption);
    ++place;
  }
  s.places_used = place - next_place_;
  if (o.step >= 2 && o.stop_allowed) {
    prompts.insert(prompts.begin(), phrases_.stop);
    targets.insert(targets.begin(), SmartwayStep::kStopOption);
  }
  for (size_t j = 0; j < prompts.size(); ++j)
    s.options.push_back(std::string(1, optionLetter(j)) + ". " + prompts[j]);
  s.option_target = targets;

  s.text = fillTemplate(phrases_.step,
                        {{"instruction", o.instruction},
                         {"history", o.step == 0 ? phrases_.first_history : history_},
                         {"planning", planning_},
                         {"step", std::to_string(o.step)},
                         {"options", pythonListRepr(s.options)}},
                        "step.txt");
  llm::Message user{"user", {}, true};
  for (size_t k = 0; k < order.size(); ++k) {
    const auto i = static_cast<size_t>(order[k]);
    if (i >= images.size() || images[i].empty()) continue;
    user.content.push_back(llm::ContentPart::ofText(
        fillTemplate(phrases_.image_label, {{"place", std::to_string(places[k])}}, "image_label")));
    user.content.push_back(llm::ContentPart::ofImage(images[i], image_mime));
    s.image_places.push_back(places[k]);
  }
  user.content.push_back(llm::ContentPart::ofText(s.text));
  s.request.messages.push_back({"system", {llm::ContentPart::ofText(phrases_.system)}});
  s.request.messages.push_back(std::move(user));
  s.request.json_object = true;
  s.request.max_tokens = 600;
  return s;
}

SmartwayOutcome SmartwayDialogue::read(const SmartwayStep& s, const std::string& reply) {
  SmartwayOutcome out;
  nlohmann::ordered_json j;  // keys in the reply's order, as json.loads keeps them
  try {
    j = pythonJsonLoads(reply);  // trainer:463 json.loads
  } catch (const core::InputError&) {
    out.note = "the reply is not JSON";
  }
  int index = 0;
  if (out.note.empty()) {
    if (!j.is_object() || !j.contains("Action")) {
      out.note = "the reply has no \"Action\"";
    } else {
      const std::string action = pythonStr(j["Action"]);  // PM:296 `str(json_output["Action"])`
      for (size_t k = 0; k < s.options.size(); ++k)
        if (action == std::string(1, optionLetter(k))) {
          index = static_cast<int>(k);
          out.exact = true;
        }
      if (!out.exact) out.note = "\"Action\" is not one of the option letters";
    }
    if (j.is_object() && j.contains("Thought") && j["Thought"].is_string())
      out.thought = j["Thought"].get<std::string>();
  }
  // parse_json_planning (PM:284-291): "New Planning" as PM:245's f-string prints it, Python's
  // str() of the value json.loads made, else no plan.
  if (j.is_object() && j.contains("New Planning"))
    out.plan = pythonStr(j["New Planning"]);
  else
    out.plan = phrases_.no_plan;
  planning_ = out.plan;

  out.option = s.options.empty() ? -1 : index;
  const int target =
      s.options.empty() ? SmartwayStep::kStopOption : s.option_target[static_cast<size_t>(index)];
  if (target == SmartwayStep::kStopOption)
    out.decision = {Decision::Kind::kStop, -1, -1};
  else if (target == SmartwayStep::kReverseOption)
    out.decision = {Decision::Kind::kReverse, -1, -1};
  else
    out.decision = {Decision::Kind::kMove, target, -1};

  next_place_ += s.places_used;
  if (out.decision.kind != Decision::Kind::kStop) {
    // make_history: the chosen option's full text, without its letter.
    const std::string& option = s.options[static_cast<size_t>(index)];
    const std::string entry =
        fillTemplate(phrases_.history_step,
                     {{"step", std::to_string(s.t)}, {"action", option.substr(3)}}, "history_step");
    history_ += (s.t == 0 ? "" : ", ") + entry;
  }
  last_was_backtrack_ = out.decision.kind == Decision::Kind::kReverse;
  return out;
}

std::string SmartwayDialogue::save() const {
  return nlohmann::json{{"history", history_},
                        {"planning", planning_},
                        {"next_place", next_place_},
                        {"last_was_backtrack", last_was_backtrack_}}
      .dump();
}

void SmartwayDialogue::restore(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    history_ = j.at("history").get<std::string>();
    planning_ = j.at("planning").get<std::string>();
    next_place_ = core::intFromJson(j.at("next_place"), "next_place");
    last_was_backtrack_ = j.at("last_was_backtrack").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(std::string("not a smartway navigator state: ") + e.what());
  }
}

}  // namespace smartway::mllm
