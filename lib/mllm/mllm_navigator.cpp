#include "mllm/mllm_navigator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/jsonl.h"
#include "llm/client.h"
#include "nav/episode.h"
#include "mllm/reply_parser.h"

namespace smartway::mllm {
namespace fs = std::filesystem;
using nav::BacktrackMode;
using nav::CandidateImages;
using nav::Decision;
using nav::decisionName;
using nav::Episode;
using nav::episodeFileName;
using nav::Fallback;
using nav::Navigator;
using nav::NavigatorConfig;
using nav::NavigatorNeeds;
using nav::NavigatorStats;
using nav::Observation;
using nav::PromptStyle;
using nav::SceneAssets;

NavigatorNeeds mllmNavigatorNeeds(const NavigatorConfig& config) {
  NavigatorNeeds needs;
  needs.tags = needs.history = needs.llm = true;
  if (config.images)
    needs.images = config.style == PromptStyle::kSmartway ? CandidateImages::kNearestView
                                                          : CandidateImages::kFacing;
  return needs;
}

nav::NavigatorEntry mllmNavigatorEntry() {
  return {nav::NavigatorType::kMllm, "a multimodal LLM through an OpenAI-compatible server",
          mllmNavigatorNeeds,
          [](const NavigatorConfig& c, const NavigatorNeeds&,
             const nav::NavigatorContext& context) -> std::unique_ptr<Navigator> {
            return std::make_unique<MllmNavigator>(c, context.llm, context.trace_dir);
          }};
}

MllmNavigator::MllmNavigator(NavigatorConfig config, std::shared_ptr<llm::Client> client,
                             fs::path trace_dir)
    : Navigator(mllmNavigatorNeeds(config)),
      config_(std::move(config)),
      client_(std::move(client)),
      trace_dir_(std::move(trace_dir)) {
  if (config_.style == PromptStyle::kSmartway)
    smartway_.emplace(SmartwayPhrases::load(config_.prompts));
  else
    templates_ = PromptTemplates::load(config_.prompts);
}

MllmNavigator::~MllmNavigator() = default;

void MllmNavigator::beginEpisode(const Episode& episode, const SceneAssets&, double) {
  begin(episode.id);
}

void MllmNavigator::begin(const std::string& episode_id) {
  plan_.clear();
  history_.clear();
  describe_pending_ = false;
  stats_ = {};
  if (smartway_) smartway_->reset();
  episode_file_ = episodeFileName(episode_id);
  trace_.reset();
  if (!trace_dir_.empty()) {
    fs::create_directories(trace_dir_);
    // A rerun of an episode (resume after a failure) starts its trace afresh.
    trace_ = std::make_unique<core::JsonlAppender>(trace_dir_ / (episode_file_ + ".jsonl"),
                                                   core::JsonlAppender::Open::kTruncate);
  }
}

namespace {
// What the agent sees where it stands: the candidates' tags, most frequent first.
std::string sceneDescription(const Observation& o) {
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& c : o.candidates)
    for (const auto& t : c.tags) {
      auto it =
          std::find_if(counts.begin(), counts.end(), [&](const auto& p) { return p.first == t; });
      if (it == counts.end())
        counts.push_back({t, 1});
      else
        ++it->second;
    }
  std::stable_sort(counts.begin(), counts.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  if (counts.empty()) return "arrived at a place with no objects recognised";
  std::string s = "arrived where you see: ";
  for (size_t i = 0; i < counts.size() && i < 8; ++i) s += (i ? ", " : "") + counts[i].first;
  return s;
}

int forwardMost(const Observation& o) {
  int best = -1;
  for (size_t i = 0; i < o.candidates.size(); ++i)
    if (best < 0 || std::abs(o.candidates[i].bearing_rad) <
                        std::abs(o.candidates[static_cast<size_t>(best)].bearing_rad))
      best = static_cast<int>(i);
  return best;
}
}  // namespace

std::string MllmNavigator::ask(const llm::ChatRequest& request,
                               std::vector<eval::TraceReply>& replies) {
  const auto r = client_->complete(request);
  ++stats_.llm_calls;
  stats_.cache_hits += r.cached;
  stats_.prompt_tokens += r.reply.prompt_tokens;
  stats_.completion_tokens += r.reply.completion_tokens;
  stats_.cost_usd += r.cost_usd;
  stats_.llm_seconds += r.latency_s;
  replies.push_back({r.reply.content, r.reply.prompt_tokens, r.reply.completion_tokens, r.cost_usd,
                     r.latency_s, r.cached, r.attempts});
  return r.reply.content;
}

std::vector<std::string> MllmNavigator::traceImages(
    int step, const std::vector<std::string>& labels,
    const std::vector<std::vector<uint8_t>>& images) {
  std::vector<std::string> files;
  if (!trace_ || !config_.trace_images) return files;
  const char* ext = client_->config().imageExtension();
  for (size_t k = 0; k < labels.size() && k < images.size(); ++k) {
    const std::string name = episode_file_ + "/step" + std::to_string(step) + "_" + labels[k] + ext;
    core::writeFileAtomic(trace_dir_ / name, std::string(images[k].begin(), images[k].end()));
    files.push_back(name);
  }
  return files;
}

void MllmNavigator::writeTrace(const eval::TraceRecord& trace) {
  if (trace_) trace_->append(trace);
}

namespace {
std::vector<std::vector<uint8_t>> encodedImages(const Observation& o, const llm::ClientConfig& lc,
                                                bool enabled) {
  std::vector<std::vector<uint8_t>> images(o.candidates.size());
  if (!enabled) return images;
  for (size_t i = 0; i < o.candidates.size(); ++i)
    if (!o.candidates[i].image.empty())
      images[i] = core::encodeRgb(o.candidates[i].image, lc.imageExtension(), lc.jpeg_quality);
  return images;
}
}  // namespace

Decision MllmNavigator::decide(const Observation& o) {
  return config_.style == PromptStyle::kSmartway ? decideSmartway(o) : decidePlus(o);
}

Decision MllmNavigator::decideSmartway(const Observation& o) {
  const auto& lc = client_->config();
  const auto images = encodedImages(o, lc, config_.images);
  const double last_move_m = o.history.empty() ? 0.0 : o.history.back().chosen.distance_m;
  const auto step = smartway_->build(o, config_.backtrack != BacktrackMode::kOff, last_move_m,
                                     images, lc.imageMime());
  eval::TraceRecord trace;
  trace.step = o.step;
  trace.style = "smartway";
  trace.prompt = step.text;
  trace.options = step.options;
  std::vector<std::string> labels;
  std::vector<std::vector<uint8_t>> sent;
  for (const int place : step.image_places) labels.push_back("place" + std::to_string(place));
  for (const auto& part : step.request.messages.back().content)
    if (part.isImage()) sent.push_back(part.image);
  trace.images = traceImages(o.step, labels, sent);
  trace.image_places = step.image_places;
  const std::string reply = ask(step.request, trace.replies);
  const auto out = smartway_->read(step, reply);
  if (!out.exact) {
    ++stats_.fallbacks;
    trace.index0_rule = out.note;  // upstream's parse_json_action: index 0
  }
  if (out.decision.kind == Decision::Kind::kReverse) ++stats_.backtracks;
  trace.action = {
      out.option >= 0 ? std::string(1, optionLetter(static_cast<size_t>(out.option))) : "",
      decisionName(out.decision.kind),
      out.option >= 0 ? step.options[static_cast<size_t>(out.option)].substr(3) : "",
      out.exact ? "letter" : "index0"};
  trace.thought = out.thought;
  trace.planning = out.plan;
  trace.history = smartway_->history();
  writeTrace(trace);
  return out.decision;
}

namespace {
// The option a reply that stayed unusable falls back to: the forward-most candidate, or STOP
// (the first option while the protocol takes no STOP yet).
int fallbackOption(const std::vector<ActionOption>& options, const Observation& o,
                   Fallback fallback) {
  const auto index = [&](auto matches) {
    return static_cast<int>(std::find_if(options.begin(), options.end(), matches) -
                            options.begin());
  };
  const int forward = forwardMost(o);
  if (fallback == Fallback::kForward && forward >= 0)
    return index([&](const ActionOption& a) {
      return a.kind == ActionOption::Kind::kMove && a.candidate == forward;
    });
  const int stop = index([](const ActionOption& a) { return a.kind == ActionOption::Kind::kStop; });
  return stop == static_cast<int>(options.size()) ? 0 : stop;
}
}  // namespace

Decision MllmNavigator::decidePlus(const Observation& o) {
  if (describe_pending_ && !history_.empty()) history_.back() += "; " + sceneDescription(o);
  describe_pending_ = false;
  const auto options = actionOptions(o, config_.backtrack);
  const auto& lc = client_->config();
  const auto images = encodedImages(o, lc, config_.images);
  auto prompt = buildStepPrompt(templates_, o, plan_, history_, options, images, lc.imageMime(),
                                lc.max_images);
  std::vector<std::string> option_texts;
  for (const auto& opt : prompt.options) option_texts.push_back(opt.text);

  eval::TraceRecord trace;
  trace.step = o.step;
  trace.prompt = prompt.text;
  std::vector<std::vector<uint8_t>> sent;
  std::vector<std::string> labels;
  for (const char letter : prompt.image_letters) {
    sent.push_back(
        images[static_cast<size_t>(prompt.options[static_cast<size_t>(letter - 'A')].candidate)]);
    labels.push_back(std::string(1, letter));
  }
  trace.images = traceImages(o.step, labels, sent);

  std::string reply = ask(prompt.request, trace.replies);
  auto parsed = parseReply(reply, option_texts);
  if (!parsed.ok) {
    ++stats_.reasks;
    llm::ChatRequest again = prompt.request;
    again.messages.push_back({"assistant", {llm::ContentPart::ofText(reply)}});
    again.messages.push_back(
        {"user",
         {llm::ContentPart::ofText(retryText(templates_, parsed.error, option_texts.size()))}});
    trace.reask_error = parsed.error;
    reply = ask(again, trace.replies);
    parsed = parseReply(reply, option_texts);
  }
  Decision d;
  std::string how = parsed.how;
  int option = parsed.option;
  if (!parsed.ok) {
    ++stats_.fallbacks;
    option = fallbackOption(prompt.options, o, config_.fallback);
    how = "fallback";
    trace.fallback_error = parsed.error;
  }
  const auto& chosen = prompt.options[static_cast<size_t>(option)];
  if (chosen.kind == ActionOption::Kind::kMove)
    d = {Decision::Kind::kMove, chosen.candidate, -1};
  else if (chosen.kind == ActionOption::Kind::kBacktrack) {
    d = {Decision::Kind::kBacktrack, -1, chosen.history_index};
    ++stats_.backtracks;
  }
  if (!parsed.plan.empty()) plan_ = parsed.plan;
  if (d.kind != Decision::Kind::kStop) {
    history_.push_back("Step " + std::to_string(history_.size() + 1) + ": " +
                       (d.kind == Decision::Kind::kBacktrack
                            ? chosen.text
                            : chosen.text.substr(0, chosen.text.find(';'))));
    describe_pending_ = true;
  }
  trace.action = {std::string(1, optionLetter(static_cast<size_t>(option))), decisionName(d.kind),
                  chosen.text, how};
  trace.thought = parsed.thought;
  trace.planning = plan_;
  writeTrace(trace);
  return d;
}

std::string MllmNavigator::saveState() const {
  return nlohmann::json{{"plan", plan_},
                        {"history", history_},
                        {"describe_pending", describe_pending_},
                        {"smartway", smartway_ ? smartway_->save() : std::string()},
                        {"stats", stats_}}
      .dump();
}

void MllmNavigator::restoreState(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    plan_ = j.at("plan").get<std::string>();
    history_ = j.at("history").get<std::vector<std::string>>();
    describe_pending_ = j.at("describe_pending").get<bool>();
    if (smartway_) smartway_->restore(j.at("smartway").get<std::string>());
    j.at("stats").get_to(stats_);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(std::string("not a navigator state: ") + e.what());
  }
}

}  // namespace smartway::mllm
