// Training throughput of the predictor head on cached features (the train_waypoint inner
// loop: forward, CWP MSE + occupancy BCE, backward, AdamW step), batch 128, next to
//   /usr/bin/python3 tests/bench/train_reference.py   (the same model and loop in Python torch)
//   build/bin/bench_train --benchmark_counters_tabular=true
#include <ATen/Context.h>
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "model/waypoint_model.h"
#include "train/loss.h"

using namespace smartway;

static void run(benchmark::State& state, model::Fusion fusion, int64_t rgb_dim, bool bf16 = false) {
  at::globalContext().setFlushDenormal(true);
  at::set_num_threads(static_cast<int>(state.range(0)));
  torch::manual_seed(0);
  const int64_t batch = 128, views = 12;
  // No dropout: the Python reference head has none (its layers are eval-mode references).
  model::WaypointPredictor p(model::PredictorOptions()
                                 .fusion(fusion)
                                 .rgb_feature_dim(rgb_dim)
                                 .hidden_dropout(0)
                                 .attention_dropout(0)
                                 .fusion_dropout(0));
  p->train();
  torch::optim::AdamW opt(p->parameters(), torch::optim::AdamWOptions(1e-6).weight_decay(0.01));
  const model::ViewFeatures features{torch::randn({batch * views, rgb_dim}),
                                     torch::randn({batch * views, 2048})};
  const auto target = torch::rand({batch, 120, 12}) * 10,
             occ = (torch::rand({batch, 120, 12}) > 0.5).to(torch::kFloat);
  const train::LossConfig cfg;
  const auto head = bf16 ? model::Precision::kBf16 : model::Precision::kFp32;
  for (auto _ : state) {
    opt.zero_grad();
    auto loss =
        train::waypointLoss(model::predictLogits(p, features, head), target, occ, cfg).total;
    loss.backward();
    opt.step();
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(state.iterations() * batch),
                                                   benchmark::Counter::kIsRate);
}

static void BM_TrainStep_DepthOnly(benchmark::State& s) { run(s, model::Fusion::kDepthOnly, 1); }
static void BM_TrainStep_SmartWay(benchmark::State& s) {
  run(s, model::Fusion::kCrossAttention, 384);
}
// predictor_bf16 training: CPU autocast in bf16 over fp32 master weights.
static void BM_TrainStep_DepthOnlyBf16(benchmark::State& s) {
  run(s, model::Fusion::kDepthOnly, 1, true);
}
static void BM_TrainStep_SmartWayBf16(benchmark::State& s) {
  run(s, model::Fusion::kCrossAttention, 384, true);
}
BENCHMARK(BM_TrainStep_DepthOnly)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);
BENCHMARK(BM_TrainStep_SmartWay)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);
BENCHMARK(BM_TrainStep_DepthOnlyBf16)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);
BENCHMARK(BM_TrainStep_SmartWayBf16)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);

BENCHMARK_MAIN();
