#include "model/panorama_predictor.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <future>
#include <random>
#include <thread>

#include "core/cpu_budget.h"
#include "core/errors.h"
#include "model/waypoint_model.h"

namespace smartway::model {
namespace {

// A depth-only model (the cheapest real one) and panoramas of random depth.
const WaypointModel& depthModel() {
  static const WaypointModel model = [] {
    WaypointModelConfig c;
    c.rgb_encoder = RgbEncoder::kNone;
    c.fusion = Fusion::kDepthOnly;
    c.random_init = true;
    torch::manual_seed(0);
    return WaypointModel(c);
  }();
  return model;
}

std::vector<core::ImageF32> randomDepth(uint32_t seed, int size = 64) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<core::ImageF32> views;
  for (int v = 0; v < 12; ++v) {
    core::ImageF32 im(size, size, 1);
    for (auto& x : im.data) x = u(rng);
    views.push_back(std::move(im));
  }
  return views;
}

// What the model gives for one panorama on its own, called directly.
std::vector<Waypoint> direct(const std::vector<core::ImageF32>& depth) {
  torch::NoGradGuard no_grad;
  const auto& m = depthModel();
  const auto in = panoramaTensors({}, depth);
  return m.waypoints(m.predict(m.encode(in.rgb, in.depth))[0]);
}

void expectSame(const std::vector<Waypoint>& a, const std::vector<Waypoint>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].row, b[i].row) << i;
    EXPECT_EQ(a[i].column, b[i].column) << i;
    EXPECT_NEAR(a[i].score, b[i].score, 1e-4) << i;
  }
}

// Several threads at once: the queue batches them, and every caller gets its own panorama's
// waypoints, as if the model had run on it alone.
void runConcurrent(int max_batch, int callers, int* largest_batch) {
  PanoramaPredictorOptions o;
  o.max_batch = max_batch;
  const PanoramaPredictor predictor(depthModel(), o);
  std::vector<std::vector<core::ImageF32>> inputs;
  for (int i = 0; i < callers; ++i) inputs.push_back(randomDepth(100 + i));
  std::vector<std::vector<Waypoint>> got(callers);
  std::vector<PredictionTiming> timing(callers);
  std::vector<std::thread> threads;
  for (int i = 0; i < callers; ++i)
    threads.emplace_back([&, i] { got[i] = predictor.predict({}, inputs[i], &timing[i]); });
  for (auto& t : threads) t.join();
  *largest_batch = 0;
  for (int i = 0; i < callers; ++i) {
    expectSame(got[i], direct(inputs[i]));
    EXPECT_GT(timing[i].encode_s, 0.0);
    EXPECT_GE(timing[i].wait_s, 0.0);
    *largest_batch = std::max(*largest_batch, timing[i].batch);
  }
}

TEST(PanoramaPredictor, ConcurrentCallersGetTheirOwnPanoramasWaypoints) {
  int largest = 0;
  runConcurrent(0, 5, &largest);
  // Five callers at once: the first panorama runs alone, the others queue behind it and run
  // together (the first takes ~0.1 s; the others arrive within microseconds).
  EXPECT_GE(largest, 2);
  runConcurrent(2, 5, &largest);
  EXPECT_LE(largest, 2);
  runConcurrent(1, 3, &largest);
  EXPECT_EQ(largest, 1);
}

TEST(PanoramaPredictor, AMalformedPanoramaFailsAloneAndTheServiceGoesOn) {
  const PanoramaPredictor predictor(depthModel());
  auto bad = randomDepth(7);
  bad[3] = core::ImageF32(32, 32, 1);  // one view of another size
  const auto good = randomDepth(8);
  std::vector<Waypoint> answer;
  std::thread other([&] { answer = predictor.predict({}, good); });
  EXPECT_THROW(predictor.predict({}, bad), core::InputError);
  other.join();
  expectSame(answer, direct(good));
  expectSame(predictor.predict({}, good), answer);
}

TEST(PanoramaPredictor, BatchSizeOutOfRangeIsRefused) {
  PanoramaPredictorOptions o;
  o.max_batch = 257;
  EXPECT_THROW(PanoramaPredictor(depthModel(), o), core::InputError);
  o.max_batch = -1;
  EXPECT_THROW(PanoramaPredictor(depthModel(), o), core::InputError);
}

TEST(PanoramaPredictor, ABatchWaitsForAllItsCoresInTheSharedBudget) {
  core::CpuBudget cpu(2);
  PanoramaPredictorOptions o;
  o.threads = 2;
  o.cpu_budget = &cpu;
  const PanoramaPredictor predictor(depthModel(), o);
  EXPECT_EQ(predictor.threads(), 2);
  const auto input = randomDepth(9);
  auto render = cpu.acquire(1);  // a worker's render holds one of the two cores
  auto answer = std::async(std::launch::async, [&] { return predictor.predict({}, input); });
  // The service queues for both cores (polled: on a loaded machine its thread may start late).
  for (int i = 0; i < 1000 && cpu.waiting() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(cpu.waiting(), 1);
  EXPECT_EQ(answer.wait_for(std::chrono::milliseconds(100)), std::future_status::timeout);
  render = core::CpuBudget::Lease();
  expectSame(answer.get(), direct(input));
  // The service hands its cores back just after it answers: polled, not raced.
  for (int i = 0; i < 1000 && cpu.freeCores() != 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(cpu.freeCores(), 2);
}

TEST(PanoramaPredictor, SaysWhetherTheModelNeedsRgb) {
  const PanoramaPredictor predictor(depthModel());
  EXPECT_FALSE(predictor.needsRgb());
  EXPECT_EQ(&predictor.model(), &depthModel());
}

}  // namespace
}  // namespace smartway::model
