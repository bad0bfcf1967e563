// Per-panorama latency of the full waypoint models (12 views: RGB 224 + depth 256 -> encoders
// -> predictor head), random weights, fp32, bf16 and (SmartWay) int8 RGB encoders, 1 and 2
// threads, labelled with the CPU's ISA. The Python side of the comparison:
// /usr/bin/python3 tests/bench/model_reference.py (same models, same inputs).
//   build/bin/bench_model --benchmark_counters_tabular=true
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>
#include <ATen/Context.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>

#include "core/cpu.h"
#include "model/waypoint_model.h"

using namespace smartway::model;

namespace {
WaypointModelConfig config(const std::string& name, Precision rgb) {
  WaypointModelConfig c;
  c.random_init = true;
  c.precision.rgb = rgb;
  if (name == "cwp") {
    c.rgb_encoder = RgbEncoder::kResNet50;
    c.fusion = Fusion::kCwp;
  }
  if (name == "depth_only") {
    c.rgb_encoder = RgbEncoder::kNone;
    c.fusion = Fusion::kDepthOnly;
  }
  if (name == "smartway") {
    c.rgb_encoder = RgbEncoder::kDinoV2Vits14Reg;
    c.fusion = Fusion::kCrossAttention;
  }
  return c;
}

// `panoramas` per call: 2 is what eval_vln's predictor service runs when two workers' panoramas
// share a batch; pano_per_s makes the rows comparable.
void run(benchmark::State& state, const std::string& name, Precision rgb, int64_t panoramas = 1) {
  const auto cpu = smartway::core::cpuInfo();
  // Emulated bf16 costs 30-70x fp32 (minutes per row): a user asks for it, it is not the default.
  if (rgb == Precision::kBf16 && !cpu.native_bf16 && !std::getenv("SMARTWAY_BENCH_EMULATED")) {
    state.SkipWithError(
        ("bf16 is emulated on " + cpu.isa() + " (30-70x fp32); SMARTWAY_BENCH_EMULATED=1 runs it")
            .c_str());
    return;
  }
  at::globalContext().setFlushDenormal(
      true);  // both sides: timings must not depend on random values
  at::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  const WaypointModel model(config(name, rgb));
  const auto rgb_views = torch::randint(0, 255, {panoramas, 12, 224, 224, 3}, torch::kUInt8);
  const auto depth = torch::rand({panoramas, 12, 256, 256});
  model.predict(model.encode(rgb_views, depth));  // warm-up (oneDNN primitive caches)
  // The fastest iteration beside the mean: on a shared host, slow iterations are other tenants.
  double best_ms = std::numeric_limits<double>::infinity();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    torch::NoGradGuard no_grad;
    benchmark::DoNotOptimize(model.predict(model.encode(rgb_views, depth)));
    best_ms = std::min(
        best_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  state.counters["best_s_per_pano"] = best_ms / 1000.0 / static_cast<double>(panoramas);
  state.counters["pano_per_s"] = benchmark::Counter(static_cast<double>(panoramas),
                                                    benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(precisionName(rgb)) + " RGB on " + cpu.isa());
}
}  // namespace

// The RGB trunk alone, on the same 12 views in two memory layouts.
static void BM_ResNet50Trunk(benchmark::State& state) {
  at::globalContext().setFlushDenormal(true);
  at::set_num_threads(1);
  ResNet50 net;
  net->eval();
  torch::NoGradGuard no_grad;
  auto x = ResNet50Impl::preprocess(torch::randint(0, 255, {12, 224, 224, 3}, torch::kUInt8));
  if (state.range(0) == 0) x = x.contiguous();
  net->forward(x);
  for (auto _ : state) benchmark::DoNotOptimize(net->forward(x));
  state.SetLabel(state.range(0) ? "channels_last" : "nchw");
}
BENCHMARK(BM_ResNet50Trunk)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

#define SMARTWAY_MODEL_BENCH(name, rgb, label)                                  \
  static void BM_##label(benchmark::State& s) { run(s, name, Precision::rgb); } \
  BENCHMARK(BM_##label)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3)

SMARTWAY_MODEL_BENCH("cwp", kFp32, CwpRgbd_fp32);
SMARTWAY_MODEL_BENCH("cwp", kBf16, CwpRgbd_bf16);
SMARTWAY_MODEL_BENCH("depth_only", kFp32, DepthOnly_fp32);
SMARTWAY_MODEL_BENCH("depth_only", kBf16, DepthOnly_bf16);
SMARTWAY_MODEL_BENCH("smartway", kFp32, SmartWay_fp32);
SMARTWAY_MODEL_BENCH("smartway", kBf16, SmartWay_bf16);
SMARTWAY_MODEL_BENCH("smartway", kInt8, SmartWay_int8);

#define SMARTWAY_MODEL_BENCH_2PANORAMAS(name, rgb, label)                          \
  static void BM_##label(benchmark::State& s) { run(s, name, Precision::rgb, 2); } \
  BENCHMARK(BM_##label)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3)

SMARTWAY_MODEL_BENCH_2PANORAMAS("smartway", kFp32, SmartWay_fp32_2panoramas);
SMARTWAY_MODEL_BENCH_2PANORAMAS("depth_only", kFp32, DepthOnly_fp32_2panoramas);

BENCHMARK_MAIN();
