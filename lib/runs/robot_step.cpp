#include "runs/robot_step.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <istream>
#include <ostream>
#include <utility>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/image.h"
#include "core/stopwatch.h"
#include "model/checkpoint.h"
#include "model/panorama_predictor.h"
#include "model/waypoint_model.h"
#include "mllm/mllm_navigator.h"
#include "runs/navigators.h"
#include "runs/robot_state.h"

namespace smartway::runs {
namespace fs = std::filesystem;
using nav::Candidate;
using nav::CandidateSource;
using nav::Decision;
using nav::decisionName;
using nav::HistoryEntry;
using nav::kCandidateSourceNames;
using nav::NavigatorConfig;
using nav::NavigatorType;
using nav::navigatorTypeName;
using nav::nearestView;
using nav::Observation;
using nav::panoramaCandidates;
using nav::TaggerType;

RobotStepConfig RobotStepConfig::fromConfig(const core::ConfigSection& root) {
  RobotStepConfig c;
  c.checkpoint = root.getString("checkpoint", "");
  c.precision = model::precisionOverride(root);
  c.candidates = root.getEnum("candidates", CandidateSource::kPredicted, kCandidateSourceNames);
  if (c.candidates == CandidateSource::kGraph)
    root.fail("candidates",
              "graph candidates need the simulator's nav graph; a robot has "
              "predicted, free_space or uniform");
  c.runner.rig = core::CameraRigConfig::fromConfig(root.section("camera"));
  c.runner.candidates = c.candidates;
  const auto nav = root.section("navigator");
  c.navigator = NavigatorConfig::fromConfig(nav);
  if (!nav.has("type")) c.navigator.type = NavigatorType::kMllm;
  if (!nav.section("tagger").has("type")) c.navigator.tagger.type = TaggerType::kNone;
  if (c.navigator.type != NavigatorType::kMllm)  // the one navigator whose memory is saved
    nav.fail("type", std::string("on a robot the navigator is mllm; ") +
                         navigatorTypeName(c.navigator.type) +
                         (navigators().needs(c.navigator).simulator
                              ? " needs the simulator"
                              : " keeps no memory between navigate_step calls"));
  if (c.navigator.tagger.type == TaggerType::kSemantic)
    nav.section("tagger").fail(
        "type", "a robot has no semantic render: use torchscript (a tagging model) or none");
  c.llm = llm::ClientConfig::fromConfig(root.section("llm"));
  model::rejectRetiredRigFlag(root);
  if (c.candidates == CandidateSource::kPredicted && c.checkpoint.empty())
    root.fail("checkpoint",
              "predicted candidates need a train_waypoint checkpoint (or candidates: free_space)");
  return c;
}

std::string RobotAction::toJson() const {
  nlohmann::json j{{"action", decisionName(kind)}, {"step", step}};
  if (kind != Decision::Kind::kStop) {
    j["bearing_deg"] = bearing_deg;
    j["distance_m"] = distance_m;
    j["rotate_angle_rad"] = -core::degToRad(bearing_deg);
  }
  return j.dump();
}

namespace {

fs::path viewFile(const fs::path& dir, const std::string& stem,
                  std::initializer_list<const char*> exts) {
  for (const char* ext : exts)
    if (fs::is_regular_file(dir / (stem + ext))) return dir / (stem + ext);
  std::string tried;
  for (const char* ext : exts) tried += std::string(tried.empty() ? "" : " or ") + stem + ext;
  throw core::InputError("navigate_step: " + dir.string() + " lacks " + tried +
                         " (12 RGB views rgb_00..rgb_11 and 12 depth views depth_00..depth_11)");
}

// The state of the episode this step continues, or a new one for `instruction`.
RobotState startOrResume(const fs::path& state_file, const std::string& instruction) {
  RobotState state;
  if (!fs::exists(state_file)) {
    if (instruction.empty())
      throw core::InputError("navigate_step: a new episode needs --instruction");
    state.instruction = instruction;
    return state;
  }
  state = readRobotState(state_file);
  if (!instruction.empty() && instruction != state.instruction)
    throw core::InputError("navigate_step: " + state_file.string() +
                           " belongs to another instruction (\"" + state.instruction.substr(0, 60) +
                           "\"); delete it to start a new episode");
  if (state.done)
    throw core::InputError("navigate_step: the episode in " + state_file.string() +
                           " already stopped; delete the state file to start a new one");
  return state;
}

// The captured views rgb_00.. and depth_00.., of the sizes the camera config gives.
sim::Panorama readCapturedViews(const fs::path& images_dir, const core::CameraRigConfig& rig) {
  sim::Panorama pano;
  char stem[32];
  for (int k = 0; k < rig.num_views; ++k) {
    std::snprintf(stem, sizeof stem, "rgb_%02d", k);
    pano.rgb.push_back(core::readRgb(viewFile(images_dir, stem, {".png", ".jpg", ".jpeg"})));
    std::snprintf(stem, sizeof stem, "depth_%02d", k);
    pano.depth.push_back(core::readDepthPng16(viewFile(images_dir, stem, {".png"})));
  }
  const auto size = [](int w, int h) { return std::to_string(w) + "x" + std::to_string(h); };
  for (size_t k = 0; k < pano.rgb.size(); ++k) {
    const auto& rgb = pano.rgb[k];
    const auto& depth = pano.depth[k];
    if (rgb.width != rig.rgb.width || rgb.height != rig.rgb.height ||
        depth.width != rig.depth.width || depth.height != rig.depth.height)
      throw core::InputError("navigate_step: view " + std::to_string(k) + " is RGB " +
                             size(rgb.width, rgb.height) + ", depth " +
                             size(depth.width, depth.height) + "; the camera config says RGB " +
                             size(rig.rgb.width, rig.rgb.height) + ", depth " +
                             size(rig.depth.width, rig.depth.height));
  }
  return pano;
}

// What the robot is told to do for decision `d`, and the history entry the move will make.
RobotAction actionOf(const Decision& d, const std::vector<Candidate>& candidates,
                     const RobotState& state, HistoryEntry& entry) {
  RobotAction action;
  action.step = state.step;
  action.kind = d.kind;
  entry = {state.position, state.yaw, {}, {}, false};
  if (d.kind == Decision::Kind::kMove) {
    const auto& cand = candidates.at(static_cast<size_t>(d.candidate));
    action.bearing_deg = core::radToDeg(cand.bearing_rad);
    action.distance_m = cand.distance_m;
    entry.chosen = cand;
    entry.chosen.image = {};
  } else if (d.kind == Decision::Kind::kBacktrack) {
    // Straight back to where that step began (the robot drove straight there), then it faces
    // away from where it was, which is the direction it drove.
    const core::Vec3 target = state.history.at(static_cast<size_t>(d.backtrack_to)).position;
    const core::Vec3 rel = target - state.position;
    action.bearing_deg = core::radToDeg(core::wrapPi(core::bearingOfVector(state.yaw, rel)));
    action.distance_m = rel.horizontalNorm();
    entry.chosen.bearing_rad = core::degToRad(action.bearing_deg);
    entry.chosen.distance_m = action.distance_m;
    entry.backtrack = true;
  } else if (d.kind == Decision::Kind::kReverse) {
    // SmartWay's blind backtrack: turn around, drive the last move's distance.
    action.bearing_deg = 180.0;
    action.distance_m = state.history.empty() ? 0.0 : state.history.back().chosen.distance_m;
    entry.chosen.bearing_rad = core::kPi;
    entry.chosen.distance_m = action.distance_m;
    entry.backtrack = true;
  }
  return action;
}

// Where the robot believes it is after `action` (dead reckoning); STOP ends the episode.
void advance(RobotState& state, const RobotAction& action, HistoryEntry entry) {
  if (action.kind == Decision::Kind::kStop) {
    state.done = true;
  } else {
    const double b = core::degToRad(action.bearing_deg);
    state.position = state.position +
                     core::directionOfBearing(state.yaw, b) * static_cast<float>(action.distance_m);
    state.yaw = core::wrapPi(state.yaw - b);
    entry.reached = state.position;
    state.history.push_back(entry);
  }
  ++state.step;
}

}  // namespace

RobotStepper::RobotStepper(RobotStepConfig config)
    : config_(std::move(config)), navigators_(setUpNavigators(config_.navigator, config_.llm)) {
  if (config_.candidates != CandidateSource::kPredicted) return;
  auto deployed = model::loadModelForRig(config_.checkpoint, config_.precision, config_.runner.rig);
  model_ = std::move(deployed.model);
  if (const auto what = deployed.adapted.describe(config_.runner.rig); !what.empty())
    spdlog::info("navigate_step: {}", what);
  predictor_ = std::make_unique<model::PanoramaPredictor>(*model_);
}

RobotStepper::~RobotStepper() = default;  // the predictor's service ends before its model

RobotAction RobotStepper::step(const fs::path& images_dir, const std::string& instruction,
                               const fs::path& state_file, const fs::path& trace_dir) const {
  const RobotStepConfig& c = config_;
  RobotState state = startOrResume(state_file, instruction);
  const auto pano = readCapturedViews(images_dir, c.runner.rig);
  Observation o;
  o.step = state.step;
  o.position = state.position;
  o.yaw = state.yaw;
  o.instruction = state.instruction;
  o.history = state.history;
  o.candidates = panoramaCandidates(c.candidates, predictor_.get(), pano.rgb, pano.depth, c.runner,
                                    state.position, state.yaw);
  // Each candidate's picture: the captured view nearest its bearing.
  for (auto& cand : o.candidates) {
    cand.image =
        pano.rgb[static_cast<size_t>(nearestView(cand.bearing_rad, c.runner.rig.num_views))];
    cand.tags = navigators_.tagger->tags({nullptr, {}, c.runner.rig.rgb.hfov_deg, &cand.image});
  }
  // The MLLM navigator itself, not navigators().make(): its memory crosses steps in the state file.
  mllm::MllmNavigator navigator(c.navigator, navigators_.context.llm, trace_dir);
  navigator.begin("robot_step_" + std::to_string(state.step));            // one trace file per step
  if (!state.navigator.empty()) navigator.restoreState(state.navigator);  // a resumed episode
  const Decision d = o.candidates.empty() ? Decision{} : navigator.decide(o);
  HistoryEntry entry;
  const RobotAction action = actionOf(d, o.candidates, state, entry);
  advance(state, action, entry);
  state.navigator = navigator.saveState();
  writeRobotState(state_file, state);
  return action;
}

namespace {
// A request is a few paths and a sentence; a longer line is refused without being held whole.
constexpr size_t kMaxRequestBytes = 64 * 1024;

// The next line of `in` (without its newline), its first kMaxRequestBytes kept; false at the end.
bool readRequestLine(std::istream& in, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  bool any = false;
  for (std::streambuf* buf = in.rdbuf();;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) return any;
    any = true;
    if (c == '\n') return true;
    if (line.size() < kMaxRequestBytes)
      line.push_back(static_cast<char>(c));
    else
      too_long = true;
  }
}
}  // namespace

int serveRobotSteps(const RobotStepper& stepper, std::istream& in, std::ostream& out) {
  int failed = 0;
  std::string line;
  for (bool too_long = false; readRequestLine(in, line, too_long);) {
    if (!too_long && line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::string reply;
    try {
      const auto start = core::SteadyClock::now();
      if (too_long)
        throw core::InputError("navigate_step --serve: a request line longer than " +
                               std::to_string(kMaxRequestBytes / 1024) + " KiB (\"" +
                               line.substr(0, 80) + "...\")");
      const auto r = parseStepRequest(line);
      const auto action = stepper.step(r.images, r.instruction, r.state, r.trace);
      reply = action.toJson();
      spdlog::info("navigate_step --serve: {} step {}: {} in {:.3f} s", r.state.string(),
                   action.step, decisionName(action.kind), core::secondsSince(start));
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      ++failed;
      reply = stepErrorReply(e.what(), core::exitCodeOf(e));
    }
    out << reply << std::endl;  // flushed: the robot waits on it
  }
  return failed;
}

}  // namespace smartway::runs
