// Episode throughput of the navigation loop on 16 episodes in two procedural houses (repeated
// for runs of more than two workers, so that each worker runs as many: episodesFor), with the
// trained-size depth-only and SmartWay predictors (random weights: the timing does not depend
// on them) behind eval_vln's one predictor service (model/panorama_predictor.h):
//   OraclePredicted   the oracle navigator, 1 and 2 workers: episodes/min, where a step's time
//                     goes (render, queue wait, encode and predict shares, candidate images, tags,
//                     navigate, move), the CPU seconds and page faults a step costs, and model_ms, the same
//                     model's encoders and head on one panorama called directly in this process
//                     (what bench_model times) before each run and after the last, so
//                     encode_vs_model is the step's overhead and model_spread how far the host's
//                     speed moved meanwhile (slowest / fastest direct timing)
//   MllmLoopback500ms the MLLM navigator against a loopback server answering after 500 ms, beside
//                     the bound the hardware allows: min(workers x the one-worker rate,
//                     cores / the one-worker run's CPU seconds per episode), both measured here
//   build/bin/bench_nav --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/config.h"
#include "core/hash.h"
#include "core/stopwatch.h"
#include "data/nav_graph.h"
#include "model/checkpoint.h"
#include "core/cpu.h"
#include "model/panorama_predictor.h"
#include "model/waypoint_model.h"
#include "model/weights.h"
#include "nav/episode_generator.h"
#include "runs/vln_evaluation.h"
#include "sim/house_generator.h"
#include "testing/llm_server.h"

using namespace smartway;
namespace fs = std::filesystem;

namespace {
constexpr int kEpisodes = 16;  // 8 in each of two houses
constexpr int kRounds = 4;     // copies of them in the episode file

struct World {
  fs::path dir = fs::temp_directory_path() / ("smartway_bench_nav_" + std::to_string(::getpid()));
  fs::path depth_only = dir / "depth_only.pt", smartway = dir / "smartway.pt";
  World() {
    std::vector<nav::Episode> episodes;
    sim::HouseGeneratorConfig hc;
    hc.min_rooms = hc.max_rooms = 5;
    for (uint64_t seed : {800, 801}) {
      const auto house = sim::HouseGenerator(hc).generate(seed, sim::houseName(seed));
      const auto navmesh = sim::NavMesh::build(house.scene);
      std::mt19937_64 rng(seed);
      data::NavGraphConfig gc;
      gc.spacing_m = 1.5;
      data::writeNavGraphs(dir / "scenes" / (house.name + ".graph.json"),
                           {data::buildNavGraph(navmesh, house.name, gc, rng)});
      sim::writeHouseFiles(dir / "scenes", house, navmesh);
      nav::SceneCacheOptions so;
      so.scenes_dir = dir / "scenes";
      const auto assets = nav::loadSceneAssets(house.name, so);
      nav::EpisodeGeneratorConfig ec;
      ec.episodes_per_scene = 8;
      const auto found = nav::generateEpisodes(*assets, *assets->graph, ec, rng);
      episodes.insert(episodes.end(), found.begin(), found.end());
    }
    // The 16 episodes, then the same 16 again under new ids (kRounds in all): runs with more
    // workers take more of them (episodesFor), and every round costs what the first does.
    std::vector<nav::Episode> rounds = episodes;
    for (int round = 1; round < kRounds; ++round)
      for (auto e : episodes) {
        e.id += "_round" + std::to_string(round);
        rounds.push_back(std::move(e));
      }
    nav::writeEpisodes(rounds, dir / "val.json.gz", dir / "val_gt.json.gz");
    saveRandom(depth_only, "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n");
    saveRandom(smartway,
               "rgb_encoder: dinov2_vits14_reg\nfusion: cross_attention\nrandom_init: true\n");
  }
  static void saveRandom(const fs::path& file, const std::string& yaml) {
    const auto cfg = core::Config::fromString(yaml);
    auto model = model::buildSeededModel(model::WaypointModelConfig::fromConfig(cfg.root()), 0);
    model::saveCheckpoint(file, {yaml,
                                 1,
                                 model::stateDict(*model->predictor()),
                                 {},
                                 model::encoderWeightsHash(*model),
                                 "{}",
                                 0,
                                 0});
  }
  // Predictor argument: 0 graph candidates (no predictor), 1 depth-only, 2 SmartWay.
  fs::path checkpointOf(int64_t predictor) const { return predictor == 2 ? smartway : depth_only; }
  ~World() { fs::remove_all(dir); }
};
World& world() {
  static World w;
  return w;
}
}  // namespace

namespace {
const char* predictorName(int64_t predictor) {
  return predictor == 0 ? "graph" : predictor == 1 ? "depth_only" : "smartway";
}

// This process's CPU seconds and minor page faults (memory the kernel maps and zeroes, e.g. a
// freshly mmapped tensor) so far.
struct Usage {
  double cpu_s = 0, minor_faults = 0;
};
Usage processUsage() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return {static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec),
          static_cast<double>(u.ru_minflt)};
}

// Episodes a run of `workers` takes: the first 16 (8 with SmartWay's ~0.8-1.8 s of encoders a
// step) for one and two workers, and as many per worker beyond (ours): with 16 episodes, eight
// workers ran two each, so the rate measured mostly the start, where all eight render at once,
// and the end, where they run out of episodes one by one (the depth-only 500 ms row on the Zen 5
// EPYC: 76-84 % of the bound at 16 episodes, 88-89 % at 64; README "Benchmarks").
int episodesFor(int64_t workers, int64_t predictor) {
  const int first = predictor == 2 ? kEpisodes / 2 : kEpisodes;
  return std::min(kRounds * kEpisodes, std::max(first, first / 2 * static_cast<int>(workers)));
}

runs::VlnEvalConfig evalConfig(int64_t workers, int64_t predictor) {
  auto& w = world();
  runs::VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.dir / "scenes";
  c.checkpoint = w.checkpointOf(predictor);
  c.runner.candidates = predictor ? nav::CandidateSource::kPredicted : nav::CandidateSource::kGraph;
  c.subset.limit = episodesFor(workers, predictor);
  c.workers = static_cast<int>(workers);
  c.vis_episodes = 0;
  return c;
}

// Per-step seconds summed from a run's episodes.jsonl.
struct StepProfile {
  int64_t steps = 0;
  std::map<std::string, double> seconds;
  void add(const fs::path& jsonl) {
    std::ifstream in(jsonl);
    for (std::string line; std::getline(in, line);) {
      const auto record = nlohmann::json::parse(line);  // named: a temporary's member would dangle
      for (const auto& step : record.at("steps")) {
        for (const auto& [key, value] : step.at("seconds").items())
          seconds[key] += value.get<double>();
        ++steps;
      }
    }
  }
};

// The model's encoders and head on one panorama of the rig's sizes, called directly (bench_model's
// measure): the floor the step's encode + predict shares are compared with. Timed before every
// eval_vln run and after the last, so that the comparison brackets the runs: a shared host's
// speed drifts (1.5x within minutes on the 2-core AVX2 EPYC), and one timing after the runs
// compares the steps with another moment's speed. The spread of the brackets is printed beside it.
class DirectModel {
 public:
  explicit DirectModel(const fs::path& checkpoint)
      : model_(model::modelFromCheckpoint(model::loadCheckpoint(checkpoint))) {
    const core::CameraRigConfig rig;
    rgb_ =
        torch::randint(0, 255, {1, rig.num_views, rig.rgb.height, rig.rgb.width, 3}, torch::kUInt8);
    depth_ = torch::rand({1, rig.num_views, rig.depth.height, rig.depth.width});
    torch::NoGradGuard no_grad;
    model_->predict(model_->encode(rgb_, depth_));  // warm-up, as bench_model
  }
  /// Times two calls now; ms per call.
  void measure() {
    torch::NoGradGuard no_grad;
    const auto t0 = core::SteadyClock::now();
    for (int i = 0; i < 2; ++i)
      benchmark::DoNotOptimize(model_->predict(model_->encode(rgb_, depth_)));
    brackets_ms_.push_back(500.0 * core::secondsSince(t0));
  }
  double meanMs() const {
    double sum = 0;
    for (const double ms : brackets_ms_) sum += ms;
    return sum / static_cast<double>(std::max<size_t>(1, brackets_ms_.size()));
  }
  /// Slowest over fastest bracket: how far the host's speed moved during the runs.
  double spread() const {
    const auto [lo, hi] = std::minmax_element(brackets_ms_.begin(), brackets_ms_.end());
    return brackets_ms_.empty() ? 1.0 : *hi / *lo;
  }

 private:
  std::unique_ptr<model::WaypointModel> model_;
  torch::Tensor rgb_, depth_;
  std::vector<double> brackets_ms_;
};

// One worker's rate and CPU seconds per episode, per predictor, from the workers=1 run of the same
// benchmark (run first): the bound uses the one-worker CPU cost, the work itself, so contention
// at more workers shows as a lower fraction, not as a lower bound.
struct OneWorker {
  double rate = 0, cpu_per_episode = 0;
};
std::map<std::string, OneWorker>& oneWorker() {
  static std::map<std::string, OneWorker> runs;
  return runs;
}
}  // namespace

static void BM_EvalVln_OraclePredicted(benchmark::State& state) {
  const int64_t predictor = state.range(1);
  auto c = evalConfig(state.range(0), predictor);
  c.navigator.type = nav::NavigatorType::kOracle;
  at::set_num_threads(
      static_cast<int>(std::thread::hardware_concurrency()));  // the service's pool: all cores
  int64_t episodes = 0;
  StepProfile profile;
  double cpu = 0, faults = 0;
  DirectModel direct(c.checkpoint);
  for (auto _ : state) {
    state.PauseTiming();
    direct.measure();
    state.ResumeTiming();
    const fs::path out = world().dir / ("run_" + std::to_string(episodes));
    const Usage before = processUsage();
    const auto s = runs::runVlnEvaluation(c, out);
    const Usage after = processUsage();
    cpu += after.cpu_s - before.cpu_s;
    faults += after.minor_faults - before.minor_faults;
    episodes += s.ran_now;
    profile.add(out / "episodes.jsonl");
    fs::remove_all(out);
  }
  state.counters["episodes_per_min"] =
      benchmark::Counter(static_cast<double>(episodes) * 60.0, benchmark::Counter::kIsRate);
  const double n = static_cast<double>(std::max<int64_t>(1, profile.steps));
  for (const char* key :
       {"render", "wait", "encode", "predict", "images", "tag", "navigate", "move"})
    state.counters[std::string(key) + "_ms"] = 1000 * profile.seconds[key] / n;
  state.counters["cpu_ms_per_step"] = 1000 * cpu / n;
  state.counters["faults_per_step"] = faults / n;
  direct.measure();
  const double model_ms = direct.meanMs();
  state.counters["model_ms"] = model_ms;
  state.counters["model_spread"] = direct.spread();
  state.counters["encode_vs_model"] =
      1000 * (profile.seconds["encode"] + profile.seconds["predict"]) / n / model_ms;
  state.SetLabel(std::string(predictorName(predictor)) + " on " + core::kernelsLabel());
}
BENCHMARK(BM_EvalVln_OraclePredicted)
    ->ArgNames({"workers", "predictor"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 2})
    ->Args({2, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

// The MLLM navigator against a loopback OpenAI-compatible server that answers after 500 ms (as
// GPT-4o roughly does), with the candidates' images: the LLM wait must not hold a core, so the
// rate should reach the hardware's bound (printed beside it, with the fraction reached).
static void BM_EvalVln_MllmLoopback500ms(benchmark::State& state) {
  const int64_t workers = state.range(0), predictor = state.range(1);
  smartway::testing::LlmTestServer server(
      [](const std::string&, int) {
        auto r = smartway::testing::chatReply("Action: A", 1500, 40);
        r.delay_s = 0.5;
        return r;
      },
      32);
  auto c = evalConfig(workers, predictor);
  c.navigator.type = nav::NavigatorType::kMllm;
  c.llm.base_url = server.baseUrl();
  c.llm.api_key_env = "";
  c.llm.cache = llm::CacheMode::kOff;
  c.llm.max_concurrency = 16;
  at::set_num_threads(static_cast<int>(std::thread::hardware_concurrency()));
  int64_t episodes = 0, calls = 0;
  double cpu = 0, wall = 0;
  for (auto _ : state) {
    const fs::path out = world().dir / ("mllm_run_" + std::to_string(episodes));
    const double cpu0 = processUsage().cpu_s;
    const auto t0 = core::SteadyClock::now();
    const auto s = runs::runVlnEvaluation(c, out);
    wall += core::secondsSince(t0);
    cpu += processUsage().cpu_s - cpu0;
    episodes += s.ran_now;
    calls += s.navigator.llm_calls;
    fs::remove_all(out);
  }
  const double rate = 60.0 * static_cast<double>(episodes) / wall;
  const double cpu_per_episode = cpu / static_cast<double>(std::max<int64_t>(1, episodes));
  if (workers == 1) oneWorker()[predictorName(predictor)] = {rate, cpu_per_episode};
  const auto one = oneWorker().find(predictorName(predictor));
  const double cores = std::thread::hardware_concurrency();
  const double bound = one == oneWorker().end()
                           ? cores * 60.0 / cpu_per_episode
                           : std::min(static_cast<double>(workers) * one->second.rate,
                                      cores * 60.0 / one->second.cpu_per_episode);
  state.counters["episodes_per_min"] = rate;
  state.counters["bound_per_min"] = bound;
  state.counters["of_bound"] = rate / bound;
  state.counters["cpu_s_per_episode"] = cpu_per_episode;
  state.counters["llm_calls"] = static_cast<double>(calls);
  state.counters["episodes"] = static_cast<double>(episodes);
  state.SetLabel(std::string(predictorName(predictor)) + " on " + core::kernelsLabel());
}
BENCHMARK(BM_EvalVln_MllmLoopback500ms)
    ->ArgNames({"workers", "predictor"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({4, 0})
    ->Args({8, 0})
    ->Args({1, 1})
    ->Args({8, 1})
    ->Args({1, 2})
    ->Args({8, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
