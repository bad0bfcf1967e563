#include "model/panorama_predictor.h"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>
#include <tuple>

#include "core/cpu_budget.h"
#include "core/errors.h"
#include "core/stopwatch.h"
#include "model/parallel.h"
#include "model/waypoint_model.h"

namespace smartway::model {
namespace {
using Clock = core::SteadyClock;
using core::secondsSince;

struct Request {
  const std::vector<core::ImageU8>* rgb;
  const std::vector<core::ImageF32>* depth;
  Clock::time_point queued;
  std::promise<std::vector<Waypoint>> answer;
  PredictionTiming* timing;

  // Panoramas batch together only when their tensors stack: same view count and sizes.
  auto shape() const {
    const auto& r = rgb->empty() ? core::ImageU8() : rgb->front();
    const auto& d = depth->empty() ? core::ImageF32() : depth->front();
    return std::make_tuple(rgb->size(), r.width, r.height, depth->size(), d.width, d.height);
  }
};
}  // namespace

struct PanoramaPredictor::Impl {
  const WaypointModel& model;
  PanoramaPredictorOptions options;
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<Request*> queue;
  bool stopping = false;
  std::thread service;

  Impl(const WaypointModel& m, PanoramaPredictorOptions o) : model(m), options(o) {
    if (options.max_batch < 0 || options.max_batch > 256)
      throw core::InputError("batch_panoramas must be in [0, 256], got " +
                             std::to_string(options.max_batch));
    if (options.threads <= 0) options.threads = at::get_num_threads();
    // The callers' LibTorch work is the service's from now on: an idle pool of the constructing
    // thread would slow every region of the service's (model/parallel.h).
    releaseCallingThreadPool();
    service = std::thread([this] { serve(); });
  }

  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
    }
    wake.notify_all();
    service.join();
  }

  // Blocks until a request is queued; false once stopping with nothing left.
  bool waitForWork() {
    std::unique_lock<std::mutex> lock(mutex);
    wake.wait(lock, [&] { return stopping || !queue.empty(); });
    return !queue.empty();
  }

  // The next batch: the oldest request and every later one of its shape, up to max_batch.
  std::vector<Request*> takeBatch() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<Request*> batch;
    const auto shape = queue.front()->shape();
    for (auto it = queue.begin(); it != queue.end();) {
      if ((options.max_batch == 0 || static_cast<int>(batch.size()) < options.max_batch) &&
          (*it)->shape() == shape) {
        batch.push_back(*it);
        it = queue.erase(it);
      } else {
        ++it;
      }
    }
    return batch;
  }

  void serve() {
    at::set_num_threads(options.threads);  // a new thread starts with OpenMP's default
    torch::NoGradGuard no_grad;
    while (waitForWork()) {
      // The cores first, then the batch: what was queued while renders held them joins it.
      const auto cores = core::CpuBudget::acquireFrom(options.cpu_budget, options.threads,
                                                      options.budget_priority);
      auto batch = takeBatch();
      run(batch);
    }
  }

  void run(std::vector<Request*>& batch) {
    // Each panorama's tensors on its own: a malformed one fails alone.
    std::vector<torch::Tensor> rgb, depth;
    std::vector<Request*> ok;
    for (auto* r : batch) {
      try {
        auto t = panoramaTensors(*r->rgb, *r->depth);
        rgb.push_back(t.rgb);
        depth.push_back(t.depth);
        ok.push_back(r);
      } catch (...) {
        r->answer.set_exception(std::current_exception());
      }
    }
    if (ok.empty()) return;
    try {
      const auto stack = [](const std::vector<torch::Tensor>& t) {
        return t.size() == 1 || !t[0].defined() ? t[0] : torch::cat(t, 0);
      };
      auto t0 = Clock::now();
      const auto features = model.encode(stack(rgb), stack(depth));
      const double encode_s = secondsSince(t0);
      t0 = Clock::now();
      const auto logits = model.predict(features);
      std::vector<std::vector<Waypoint>> answers;
      for (size_t i = 0; i < ok.size(); ++i)
        answers.push_back(model.waypoints(logits[static_cast<int64_t>(i)]));
      const double predict_s = secondsSince(t0);
      const double n = static_cast<double>(ok.size());
      for (size_t i = 0; i < ok.size(); ++i) {
        if (auto* t = ok[i]->timing) {
          t->batch = static_cast<int>(ok.size());
          t->encode_s = encode_s / n;
          t->predict_s = predict_s / n;
          t->wait_s = std::max(0.0, secondsSince(ok[i]->queued) - t->encode_s - t->predict_s);
        }
        ok[i]->answer.set_value(std::move(answers[i]));
      }
    } catch (...) {
      for (auto* r : ok) r->answer.set_exception(std::current_exception());
    }
  }
};

PanoramaPredictor::PanoramaPredictor(const WaypointModel& model, PanoramaPredictorOptions options)
    : impl_(std::make_unique<Impl>(model, options)) {}

PanoramaPredictor::~PanoramaPredictor() = default;

std::vector<Waypoint> PanoramaPredictor::predict(const std::vector<core::ImageU8>& rgb,
                                                 const std::vector<core::ImageF32>& depth,
                                                 PredictionTiming* timing) const {
  Request request{&rgb, &depth, Clock::now(), {}, timing};
  auto answer = request.answer.get_future();
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->queue.push_back(&request);
  }
  impl_->wake.notify_one();
  return answer.get();
}

const WaypointModel& PanoramaPredictor::model() const { return impl_->model; }

int PanoramaPredictor::threads() const { return impl_->options.threads; }

bool PanoramaPredictor::needsRgb() const { return impl_->model.rgbEncoder() != nullptr; }

int intraOpThreads() { return at::get_num_threads(); }

}  // namespace smartway::model
