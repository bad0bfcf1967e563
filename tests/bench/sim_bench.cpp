// Simulator throughput on a procedural house: full 12-view panoramas (RGB 224 + depth 256,
// shaded, written into images) next to bare Embree primary-ray casting on the same scene,
// the ceiling the renderer can approach. Threads: the pool size given as the argument.
//   build/bin/bench_sim --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "core/camera_rig.h"
#include "core/stopwatch.h"
#include "sim/house_generator.h"
#include "sim/navmesh.h"
#include "sim/renderer.h"

using namespace smartway;

namespace {
using sim::Vec3;
struct Fixture {
  sim::House house = sim::HouseGenerator().generate(2, "bench");
  Vec3 position = house.rooms[0].navigable_point;
};
Fixture& fixture() {
  static Fixture f;
  return f;
}
}  // namespace

// Bare Embree rays per second on the same scene and pool, timed here so that each panorama row
// carries its own ceiling from the same run (of_bare = panorama Mrays/s / bare Mrays/s).
double bareMraysPerSecond(const sim::Renderer& renderer, const sim::CameraPose& pose) {
  const int frames = 12;
  renderer.castRays(pose, frames);  // warm
  const auto t0 = core::SteadyClock::now();
  int rounds = 0;
  while (core::secondsSince(t0) < 0.5) {
    renderer.castRays(pose, frames);
    ++rounds;
  }
  const double s = core::secondsSince(t0);
  return rounds * frames * 256.0 * 256.0 / 1e6 / s;
}

// Second argument: 0 RGB and depth, 1 depth only (what the depth-only predictor renders), 2 RGB only.
static void BM_Panorama(benchmark::State& state) {
  auto& f = fixture();
  const sim::Renderer renderer(f.house.scene, {static_cast<int>(state.range(0))});
  const core::CameraRigConfig rig;  // RGB 224, depth 256, 12 views
  const bool rgb = state.range(1) != 1, depth = state.range(1) != 2;
  double yaw = 0;
  const auto t0 = core::SteadyClock::now();
  for (auto _ : state) {
    auto pano = renderer.renderPanorama(f.position, yaw, rig, rgb, depth);
    benchmark::DoNotOptimize(pano.view_yaws.data());
    yaw += 0.1;
  }
  const double rays = 12.0 * ((rgb ? 224 * 224 : 0) + (depth ? 256 * 256 : 0));
  const double seconds = core::secondsSince(t0);
  const double mrays = state.iterations() * rays / 1e6;
  state.counters["pano/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["Mrays/s"] = benchmark::Counter(mrays, benchmark::Counter::kIsRate);
  const double bare = bareMraysPerSecond(renderer, {f.position + Vec3{0.f, 1.25f, 0.f}, 0.0});
  state.counters["bare_Mrays/s"] = bare;
  state.counters["of_bare"] = mrays / seconds / bare;
  state.SetLabel(state.range(1) == 0 ? "rgb+depth" : state.range(1) == 1 ? "depth" : "rgb");
}
BENCHMARK(BM_Panorama)
    ->ArgNames({"threads", "kinds"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({2, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

static void BM_RawRays(benchmark::State& state) {
  auto& f = fixture();
  const sim::Renderer renderer(f.house.scene, {static_cast<int>(state.range(0))});
  const sim::CameraPose pose{f.position + Vec3{0.f, 1.25f, 0.f}, 0.0};
  const int frames = 12;  // one 256 x 256 frame per view
  for (auto _ : state) benchmark::DoNotOptimize(renderer.castRays(pose, frames));
  state.counters["Mrays/s"] = benchmark::Counter(state.iterations() * frames * 256.0 * 256.0 / 1e6,
                                                 benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RawRays)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

static void BM_NavMeshBuild(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(sim::NavMesh::build(f.house.scene).polygonCount());
}
BENCHMARK(BM_NavMeshBuild)->Unit(benchmark::kMillisecond);

static void BM_Geodesic(benchmark::State& state) {
  auto& f = fixture();
  const auto nav = sim::NavMesh::build(f.house.scene);
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    state.PauseTiming();
    const Vec3 a = nav.randomPoint(rng), b = nav.randomPoint(rng);
    state.ResumeTiming();
    benchmark::DoNotOptimize(nav.geodesicDistance(a, b));
  }
}
BENCHMARK(BM_Geodesic)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
