#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// The one owner of a waypoint model that many threads ask for waypoints (eval_vln's workers, the
// robot step, the runner's tests). Callers queue panoramas; one service thread takes what the
// queue holds (up to `max_batch` panoramas of one size), runs the encoders and the head on them as
// one batch with all of LibTorch's intra-op threads, and hands every caller its waypoints. The
// callers never run LibTorch themselves, so N workers share one thread pool instead of running N
// pools over the same cores (issue 24: two workers each encoding with every core were 45 %
// slower than one), and a worker renders its next panorama while the service encodes another's.
//
// This header stays free of LibTorch: the navigation loop includes it.
#include <memory>
#include <vector>

#include "core/image.h"
#include "model/nms.h"

namespace smartway::core {
class CpuBudget;
}

namespace smartway::model {

class WaypointModel;

struct PanoramaPredictorOptions {
  int max_batch = 0;  ///< panoramas per batch; 0: all that the queue holds, [0, 256]
  int threads = 0;    ///< the service thread's LibTorch intra-op threads; 0: the constructing
                      ///< thread's at::get_num_threads() (the Run's `threads`), [0, 1024]
  /// Cores shared with the callers' own compute (their renders): each batch holds `threads` of
  /// them while it runs, so renders and batches never oversubscribe the cores. Not owned; must
  /// outlive the service. Null: none.
  core::CpuBudget* cpu_budget = nullptr;
  int budget_priority = 0;  ///< its batches' priority in cpu_budget (core::CpuBudget::acquire)
};

/// Where one panorama's time went, seconds. encode_s and predict_s are its share of its batch
/// (the batch's time over its size); wait_s is the rest of the time from queueing to the answer
/// (other batches ahead of it, and the other panoramas of its own).
struct PredictionTiming {
  double wait_s = 0.0, encode_s = 0.0, predict_s = 0.0;
  int batch = 0;  ///< panoramas in its batch
};

class PanoramaPredictor {
 public:
  /// Starts the service thread. `model` must outlive this object.
  explicit PanoramaPredictor(const WaypointModel& model, PanoramaPredictorOptions options = {});
  /// Answers what is queued, then joins the service thread.
  ~PanoramaPredictor();
  PanoramaPredictor(const PanoramaPredictor&) = delete;
  PanoramaPredictor& operator=(const PanoramaPredictor&) = delete;

  /// One panorama's waypoints (views 0..V-1; `rgb` empty for a model without an RGB encoder).
  /// Blocks until its batch ran; rethrows what its batch threw (InputError for views of sizes the
  /// model refuses). Safe from any number of threads.
  std::vector<Waypoint> predict(const std::vector<core::ImageU8>& rgb,
                                const std::vector<core::ImageF32>& depth,
                                PredictionTiming* timing = nullptr) const;

  const WaypointModel& model() const;
  /// The service's LibTorch intra-op threads.
  int threads() const;
  /// Whether the model looks at RGB (callers render it only then).
  bool needsRgb() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// LibTorch's intra-op threads on the calling thread (the Run's `threads` on a Run's thread).
int intraOpThreads();

}  // namespace smartway::model
