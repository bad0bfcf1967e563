// Episode throughput of the navigation loop: the oracle navigator with the trained-size
// depth-only predictor's candidates (random weights: the timing does not depend on them) on
// 16 episodes in two procedural houses, 1 and 2 workers, and where a step's time goes (render,
// encode, predict with NMS, navigate, move). The predictor runs once per pose by construction.
//   build/bin/bench_nav --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/config.h"
#include "core/hash.h"
#include "data/nav_graph.h"
#include "model/checkpoint.h"
#include "model/weights.h"
#include "nav/episode_generator.h"
#include "nav/vln_evaluation.h"
#include "sim/house_generator.h"
#include "testing/llm_server.h"

using namespace smartway;
namespace fs = std::filesystem;

namespace {
struct World {
  fs::path dir = fs::temp_directory_path() / ("smartway_bench_nav_" + std::to_string(::getpid()));
  fs::path checkpoint = dir / "model.pt";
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
      data::writeNavGraphs(dir / "scenes" / (house.name + ".graph.json"), {data::buildNavGraph(navmesh, house.name, gc, rng)});
      sim::writeHouseFiles(dir / "scenes", house, navmesh);
      nav::SceneCacheOptions so;
      so.scenes_dir = dir / "scenes";
      const auto assets = nav::loadSceneAssets(house.name, so);
      nav::EpisodeGeneratorConfig ec;
      ec.episodes_per_scene = 8;
      const auto found = nav::generateEpisodes(*assets, *assets->graph, ec, rng);
      episodes.insert(episodes.end(), found.begin(), found.end());
    }
    nav::writeEpisodes(episodes, dir / "val.json.gz", dir / "val_gt.json.gz");
    const std::string yaml = "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n";
    const auto cfg = core::Config::fromString(yaml);
    auto model = model::buildSeededModel(model::WaypointModelConfig::fromConfig(cfg.root()), 0);
    model::saveCheckpoint(checkpoint, {yaml, 1, model::stateDict(*model->predictor()), {}, model::encoderWeightsHash(*model), "{}", 0, 0});
  }
  ~World() { fs::remove_all(dir); }
};
World& world() {
  static World w;
  return w;
}
}  // namespace

static void BM_EvalVln_OraclePredicted(benchmark::State& state) {
  auto& w = world();
  nav::VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.dir / "scenes";
  c.checkpoint = w.checkpoint;
  c.navigator.type = "oracle";
  c.workers = static_cast<int>(state.range(0));
  at::set_num_threads(static_cast<int>(std::max<int64_t>(1, 2 / state.range(0))));
  int64_t episodes = 0, steps = 0;
  double render = 0, encode = 0, predict = 0, navigate = 0, move = 0;
  for (auto _ : state) {
    const fs::path out = w.dir / ("run_" + std::to_string(episodes));
    const auto s = nav::runVlnEvaluation(c, out);
    episodes += s.ran_now;
    std::ifstream in(out / "episodes.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto record = nlohmann::json::parse(line);  // named: a temporary's member would dangle
      for (const auto& step : record.at("steps")) {
        const auto& t = step.at("seconds");
        render += t.at("render").get<double>(), encode += t.at("encode").get<double>();
        predict += t.at("predict").get<double>();
        navigate += t.at("navigate").get<double>(), move += t.at("move").get<double>();
        ++steps;
      }
    }
    fs::remove_all(out);
  }
  state.counters["episodes_per_min"] = benchmark::Counter(static_cast<double>(episodes) * 60.0, benchmark::Counter::kIsRate);
  const double n = std::max<int64_t>(1, steps);
  state.counters["render_ms"] = 1000 * render / n;
  state.counters["encode_ms"] = 1000 * encode / n;
  state.counters["predict_ms"] = 1000 * predict / n;
  state.counters["navigate_ms"] = 1000 * navigate / n;
  state.counters["move_ms"] = 1000 * move / n;
}
BENCHMARK(BM_EvalVln_OraclePredicted)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// The MLLM navigator against a loopback OpenAI-compatible server that answers after 500 ms (as
// GPT-4o roughly does), on 16 episodes of 6 steps with the predictor's candidates and their
// images: the LLM wait must not hold a core, so 8 workers should run at least 6x one worker.
// Second argument: 0 graph candidates (the LLM wait alone), 1 the predictor's (with its ~90 ms
// of CPU a step, which two cores bound at 8 workers).
static void BM_EvalVln_MllmLoopback500ms(benchmark::State& state) {
  auto& w = world();
  smartway::testing::LlmTestServer server(
      [](const std::string&, int) {
        auto r = smartway::testing::chatReply("Action: A", 1500, 40);
        r.delay_s = 0.5;
        return r;
      },
      32);
  nav::VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.dir / "scenes";
  c.checkpoint = w.checkpoint;
  c.runner.candidates = state.range(1) ? nav::CandidateSource::kPredicted : nav::CandidateSource::kGraph;
  c.navigator.type = "mllm";
  c.llm.base_url = server.baseUrl();
  c.llm.api_key_env = "";
  c.llm.cache = llm::CacheMode::kOff;
  c.llm.max_concurrency = 16;
  c.vis_episodes = 0;
  c.workers = static_cast<int>(state.range(0));
  at::set_num_threads(1);
  int64_t episodes = 0, calls = 0;
  for (auto _ : state) {
    const fs::path out = w.dir / ("mllm_run_" + std::to_string(episodes));
    const auto s = nav::runVlnEvaluation(c, out);
    episodes += s.ran_now;
    calls += s.navigator.llm_calls;
    fs::remove_all(out);
  }
  state.counters["episodes_per_min"] = benchmark::Counter(static_cast<double>(episodes) * 60.0, benchmark::Counter::kIsRate);
  state.counters["llm_calls"] = static_cast<double>(calls);
}
BENCHMARK(BM_EvalVln_MllmLoopback500ms)
    ->ArgNames({"workers", "predicted"})
    ->Args({1, 0})->Args({2, 0})->Args({4, 0})->Args({8, 0})->Args({1, 1})->Args({8, 1})
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();
