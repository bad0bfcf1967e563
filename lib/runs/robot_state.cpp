#include "runs/robot_state.h"

#include <cmath>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_io.h"

namespace smartway::runs {
using nav::HistoryEntry;
namespace {
constexpr const char* kFormat = "smartway.navigate_step.v1";

double finite(const nlohmann::json& j, const char* what) {
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw core::InputError(std::string(what) + " is not finite");
  return v;
}
}  // namespace

RobotState parseRobotState(const std::string& text, const std::string& source) {
  RobotState s;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.at("format").get<std::string>() != kFormat) throw core::InputError("unknown format");
    s.instruction = j.at("instruction").get<std::string>();
    s.step = core::intFromJson(j.at("step"), "step");
    s.done = j.at("done").get<bool>();
    s.position = core::vec3FromJson(j.at("pose").at("position"), "pose.position");
    s.yaw = finite(j.at("pose").at("yaw"), "pose.yaw");
    const auto& history = j.at("history");
    if (!history.is_array()) throw core::InputError("history is not a list");
    for (const auto& h : history) {
      HistoryEntry e;
      e.position = core::vec3FromJson(h.at("position"), "history position");
      e.yaw = finite(h.at("yaw"), "history yaw");
      e.reached = core::vec3FromJson(h.at("reached"), "history reached");
      e.chosen.bearing_rad = core::degToRad(finite(h.at("bearing_deg"), "history bearing_deg"));
      e.chosen.distance_m = finite(h.at("distance_m"), "history distance_m");
      e.backtrack = h.at("backtrack").get<bool>();
      s.history.push_back(e);
    }
    const auto& navigator = j.at("navigator");
    if (!navigator.is_object()) throw core::InputError("navigator is not an object");
    if (!navigator.empty()) s.navigator = navigator.dump();
    if (s.step < 0 || static_cast<size_t>(s.step) != s.history.size() + (s.done ? 1 : 0))
      throw core::InputError("step " + std::to_string(s.step) + " does not match its history");
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError("navigate_step: " + source +
                           " is not a navigate_step state file: " + e.what());
  } catch (const core::InputError& e) {
    throw core::InputError("navigate_step: " + source +
                           " is not a navigate_step state file: " + e.what());
  }
  return s;
}

RobotState readRobotState(const std::filesystem::path& file) {
  return parseRobotState(core::readFile(file), file.string());
}

void writeRobotState(const std::filesystem::path& file, const RobotState& s) {
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : s.history)
    history.push_back({{"position", core::vec3Json(h.position)},
                       {"yaw", h.yaw},
                       {"reached", core::vec3Json(h.reached)},
                       {"bearing_deg", core::radToDeg(h.chosen.bearing_rad)},
                       {"distance_m", h.chosen.distance_m},
                       {"backtrack", h.backtrack}});
  const nlohmann::json j{{"format", kFormat},
                         {"instruction", s.instruction},
                         {"step", s.step},
                         {"done", s.done},
                         {"pose", {{"position", core::vec3Json(s.position)}, {"yaw", s.yaw}}},
                         {"history", history},
                         {"navigator", s.navigator.empty() ? nlohmann::json::object()
                                                           : nlohmann::json::parse(s.navigator)}};
  core::writeFileAtomic(file, j.dump(2) + "\n");
}

StepRequest parseStepRequest(const std::string& line) {
  const auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    throw core::InputError(
        "navigate_step --serve: a request is one JSON object per line, "
        "{\"images\": DIR, \"state\": FILE, \"instruction\": TEXT}; got \"" +
        line.substr(0, 80) + "\"");
  StepRequest r;
  for (const auto& [key, value] : j.items()) {
    if (!value.is_string())
      throw core::InputError("navigate_step --serve: request key \"" + key + "\" must be a string");
    const auto text = value.get<std::string>();
    if (key == "images")
      r.images = text;
    else if (key == "state")
      r.state = text;
    else if (key == "instruction")
      r.instruction = text;
    else if (key == "trace")
      r.trace = text;
    else
      throw core::InputError("navigate_step --serve: unknown request key \"" + key +
                             "\" (images, state, instruction, trace)");
  }
  if (r.images.empty() || r.state.empty())
    throw core::InputError(std::string("navigate_step --serve: the request lacks \"") +
                           (r.images.empty() ? "images" : "state") + "\"");
  return r;
}

std::string stepErrorReply(const std::string& message, int exit_code) {
  return nlohmann::json{{"error", message}, {"exit_code", exit_code}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace smartway::runs
