// Waypoint dataset builder throughput. Compare BM_HeatmapTargets with the numpy/scipy reference
// of the same step: /usr/bin/python3 tests/bench/targets_reference.py
//   build/bin/bench_data --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <random>

#include "core/config.h"
#include "data/dataset_builder.h"
#include "data/targets.h"
#include "sim/house_generator.h"
#include "sim/navmesh.h"
#include "sim/renderer.h"

using namespace smartway;
using data::Vec3;

namespace {
std::vector<std::vector<Vec3>> neighbourSets(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> pos(-3.f, 3.f);
  std::vector<std::vector<Vec3>> sets(n);
  for (auto& s : sets) {
    s.resize(4);
    for (auto& p : s) p = {pos(rng), 0.f, pos(rng)};
  }
  return sets;
}
}  // namespace

static void BM_HeatmapTargets(benchmark::State& state) {
  const auto sets = neighbourSets(256);
  const data::TargetConfig cfg;
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        data::groundTruthHeatmap({0, 0, 0}, 0.3, sets[i++ % sets.size()], cfg));
  state.counters["viewpoints/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HeatmapTargets);

static void BM_ObstacleProbe(benchmark::State& state) {
  const auto house = sim::HouseGenerator().generate(2, "bench");
  const auto nav = sim::NavMesh::build(house.scene);
  std::mt19937_64 rng(3);
  for (auto _ : state) {
    state.PauseTiming();
    const Vec3 p = nav.randomPoint(rng);
    state.ResumeTiming();
    benchmark::DoNotOptimize(data::obstacleMapFromReach(data::probeReach(nav, p, 0.0)));
  }
  state.counters["viewpoints/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObstacleProbe)->Unit(benchmark::kMicrosecond);

static void BM_OccupancyFromDepth(benchmark::State& state) {
  const auto house = sim::HouseGenerator().generate(2, "bench");
  const sim::Renderer renderer(house.scene, {1});
  const core::CameraRigConfig rig;
  const auto pano = renderer.renderPanorama(house.rooms[0].navigable_point, 0.0, rig, false, true);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        data::occupancyFromDistances(data::obstacleDistances(pano.depth, rig, {})));
  state.counters["viewpoints/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OccupancyFromDepth)->Unit(benchmark::kMicrosecond);

// The whole builder (house, navmesh, graph, 12-view RGB-D renders, targets, HDF5) on one house.
static void BM_WholeBuilder(benchmark::State& state) {
  const auto cfg =
      core::Config::fromString("procedural: {train: {count: 1, seed: 3}}\nval_seen_fraction: 0\n");
  const auto config = data::DatasetConfig::fromConfig(cfg.root());
  int viewpoints = 0;
  for (auto _ : state) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("smartway_bench_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    viewpoints +=
        data::buildWaypointDataset(config, dir, static_cast<int>(state.range(0))).viewpoints;
    std::filesystem::remove_all(dir);
  }
  state.counters["viewpoints/s"] = benchmark::Counter(viewpoints, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WholeBuilder)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

BENCHMARK_MAIN();
