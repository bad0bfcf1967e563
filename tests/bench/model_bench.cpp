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
#include <cstdlib>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "core/cpu.h"
#include "core/stopwatch.h"
#include "model/parallel.h"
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
  if (rgb == Precision::kBf16 && cpu.bf16_unrunnable) {
    state.SkipWithError(
        ("bf16 cannot run: " + cpu.onednn.describe() + " on an AVX-512 CPU").c_str());
    return;
  }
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
    const auto start = smartway::core::SteadyClock::now();
    torch::NoGradGuard no_grad;
    benchmark::DoNotOptimize(model.predict(model.encode(rgb_views, depth)));
    best_ms = std::min(best_ms, 1000.0 * smartway::core::secondsSince(start));
  }
  state.counters["best_s_per_pano"] = best_ms / 1000.0 / static_cast<double>(panoramas);
  state.counters["pano_per_s"] = benchmark::Counter(static_cast<double>(panoramas),
                                                    benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(precisionName(rgb)) + " RGB on " + smartway::core::kernelsLabel());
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

// What a SmartWay panorama cannot go below with these kernels on this CPU: the encoders' GEMMs
// and convolutions of one 12-view panorama, each timed alone on inputs made in advance, without
// the norms, GELU, softmax, quantization ranges, copies and adds between them. Every iteration
// runs the whole model (as the SmartWay row of the same precision) and then the kernels, so
// `floor_of_model` is a paired ratio that this host's drift cannot bias. Shapes come from
// DinoV2Options; the Linear layers run at `rgb` (int8: Int8Linear, as `precision.rgb: int8`),
// the rest fp32. `conv_s` is the DD-PPO encoder whole (its GroupNorms included) and DINOv2's
// patch embedding. `linear_gops`, the GEMMs' rate, says how fast the host ran in this run.
static void smartWayFloor(benchmark::State& state, Precision rgb) {
  at::globalContext().setFlushDenormal(true);
  at::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  torch::NoGradGuard no_grad;
  const WaypointModel model(config("smartway", rgb));
  const auto rgb_views = torch::randint(0, 255, {1, 12, 224, 224, 3}, torch::kUInt8);
  const auto depth = torch::rand({1, 12, 256, 256});

  const DinoV2Options vit;
  const int64_t views = 12, c = vit.embed_dim(), heads = vit.heads(), d = c / heads;
  const int64_t tokens = (224 / vit.patch_size()) * (224 / vit.patch_size()) + 1 +
                         vit.register_tokens();  // 261 for ViT-S/14-reg at 224 px
  struct Layer {
    torch::nn::Linear fp32;
    std::optional<Int8Linear> int8;
    torch::Tensor input;
  };
  std::vector<Layer> layers;  // one block's qkv, proj, fc1, fc2; the 12 blocks share them
  double linear_ops = 0;      // multiplies and adds of the 48 GEMMs
  for (const auto& [in, out] :
       {std::pair{c, 3 * c}, {c, c}, {c, vit.mlp_ratio() * c}, {vit.mlp_ratio() * c, c}}) {
    linear_ops += 2.0 * static_cast<double>(vit.depth() * views * tokens * in * out);
    torch::nn::Linear linear(in, out);
    std::optional<Int8Linear> int8;
    if (rgb == Precision::kInt8) int8.emplace(linear);
    layers.push_back({linear, int8, torch::randn({views, tokens, in})});
  }
  const auto q = torch::randn({views, heads, tokens, d}), k = torch::randn_like(q),
             v = torch::randn_like(q);
  auto depth_encoder = model.depthEncoder();
  const auto depth_views = torch::rand({views, 1, 256, 256});
  torch::nn::Conv2d patch_embed(
      torch::nn::Conv2dOptions(3, c, vit.patch_size()).stride(vit.patch_size()));
  const auto pixels = torch::randn({views, 3, 224, 224});

  const auto gemms = [&] {
    for (int64_t block = 0; block < vit.depth(); ++block)
      for (auto& layer : layers)
        benchmark::DoNotOptimize(layer.int8 ? (*layer.int8)(layer.input)
                                            : layer.fp32->forward(layer.input));
  };
  const auto attention = [&] {  // q k^T and (q k^T) v per image and head, as the model runs them
    for (int64_t block = 0; block < vit.depth(); ++block)
      parallelFor(0, views * heads, [&](int64_t begin, int64_t end) {
        auto scores = torch::empty({tokens, tokens}), out = torch::empty({tokens, d});
        for (int64_t i = begin; i < end; ++i) {
          torch::mm_out(scores, q[i / heads][i % heads], k[i / heads][i % heads].t());
          torch::mm_out(out, scores, v[i / heads][i % heads]);
        }
      });
  };
  const auto convolutions = [&] {
    benchmark::DoNotOptimize(depth_encoder->forward(depth_views));
    benchmark::DoNotOptimize(patch_embed->forward(pixels));
  };
  const auto panorama = [&] {
    benchmark::DoNotOptimize(model.predict(model.encode(rgb_views, depth)));
  };
  const auto timed = [](const auto& work) {
    const auto start = smartway::core::SteadyClock::now();
    work();
    return smartway::core::secondsSince(start);
  };
  panorama(), gemms(), attention(), convolutions();  // warm-up (oneDNN primitive caches)
  double model_s = 0, linear_s = 0, attention_s = 0, conv_s = 0;
  for (auto _ : state) {
    model_s += timed(panorama);
    linear_s += timed(gemms);
    attention_s += timed(attention);
    conv_s += timed(convolutions);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["model_s"] = model_s / n;
  state.counters["linear_s"] = linear_s / n;
  // GFLOPS at fp32, GOPS at int8: a shared host's speed moves 1.5x within minutes.
  state.counters["linear_gops"] = linear_ops * n / linear_s / 1e9;
  state.counters["attention_s"] = attention_s / n;
  state.counters["conv_s"] = conv_s / n;
  state.counters["floor_s"] = (linear_s + attention_s + conv_s) / n;
  state.counters["floor_of_model"] = (linear_s + attention_s + conv_s) / model_s;
  state.SetLabel(std::string(precisionName(rgb)) + " Linear on " + smartway::core::kernelsLabel());
}
static void BM_SmartWayFloor_fp32(benchmark::State& s) { smartWayFloor(s, Precision::kFp32); }
static void BM_SmartWayFloor_int8(benchmark::State& s) { smartWayFloor(s, Precision::kInt8); }
BENCHMARK(BM_SmartWayFloor_fp32)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_SmartWayFloor_int8)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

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
