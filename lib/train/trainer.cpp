#include "train/trainer.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/fault.h"
#include "core/heap.h"
#include "core/jsonl.h"
#include "core/plot.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "data/waypoint_store.h"
#include "eval/metrics_json.h"
#include "model/checkpoint.h"
#include "model/nms.h"
#include "model/weights.h"
#include "train/evaluation.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace fs = std::filesystem;

core::ResultSettingsOptions trainResultSettings(bool resume) {
  core::ResultSettingsOptions o;
  o.results_file = resume ? "checkpoints/latest.pt" : "";
  o.refuse_other_settings = false;
  o.free_keys = {"threads",
                 "train.epochs",
                 "train.checkpoint_every",
                 "train.feature_batch",
                 "train.cache_dir",
                 "model.precision.allow_emulated"};
  return o;
}

TrainConfig TrainConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  TrainConfig c;
  c.train_data = s.requireString("train_data");
  c.extra_train_data = s.getStrings("extra_train_data", {});
  for (const auto& path : c.extra_train_data)
    if (!fs::exists(path)) s.fail("extra_train_data", "file not found: " + path);
  c.val_data = s.requireString("val_data");
  c.cache_dir = s.getString("cache_dir", "");
  c.epochs = s.getInt("epochs", c.epochs, Bounds::between(1, 100000));
  c.batch_size = s.getInt("batch_size", c.batch_size, Bounds::between(1, 65536));
  c.lr = s.getDouble("lr", c.lr, Bounds::positive());
  c.weight_decay = s.getDouble("weight_decay", c.weight_decay, Bounds::atLeast(0));
  c.loss = LossConfig::fromConfig(s);
  c.best_metric = s.getEnum("best_metric", c.best_metric, kBestMetricNames);
  c.cwp_compat_metrics = s.getBool("cwp_compat_metrics", c.cwp_compat_metrics);
  c.seed = static_cast<uint64_t>(s.getInt("seed", 0, Bounds::atLeast(0)));
  c.feature_batch = s.getInt("feature_batch", c.feature_batch, Bounds::between(1, 1024));
  c.checkpoint_every = s.getInt("checkpoint_every", c.checkpoint_every, Bounds::between(1, 100000));
  if (!c.cache_dir.empty()) {  // one folder for every split's cache: their file names must differ
    std::vector<std::string> stems{fs::path(c.train_data).stem().string(),
                                   fs::path(c.val_data).stem().string()};
    for (const auto& path : c.extra_train_data) {
      const auto stem = fs::path(path).stem().string();
      if (std::find(stems.begin(), stems.end(), stem) != stems.end())
        s.fail(
            "extra_train_data",
            path +
                " has the file name of another split, and cache_dir puts every split's feature "
                "cache in one folder; leave cache_dir unset (each split caches beside its file)");
      stems.push_back(stem);
    }
  }
  for (const auto* path : {&c.train_data, &c.val_data})
    if (!fs::exists(*path))
      s.fail(path == &c.train_data ? "train_data" : "val_data", "file not found: " + *path);
  return c;
}

bool betterMetric(BestMetric metric, double candidate, double best) {
  return (metric == BestMetric::kOpenPct || metric == BestMetric::kWayscore) ? candidate > best
                                                                             : candidate < best;
}

double metricValue(BestMetric metric, const EpochRecord& r) {
  switch (metric) {
    case BestMetric::kOpenPct: return r.val.open_pct;
    case BestMetric::kChamfer: return r.val.chamfer;
    case BestMetric::kHausdorff: return r.val.hausdorff;
    case BestMetric::kWayscore: return r.val.wayscore;
    case BestMetric::kNumDeltaAbs: return r.val.num_delta_abs;
    case BestMetric::kValLoss: return r.val_loss;
  }
  return r.val_loss;
}

namespace {

std::vector<int64_t> range(int64_t from, int64_t to) {
  std::vector<int64_t> v;
  for (int64_t i = from; i < to; ++i) v.push_back(i);
  return v;
}

// The key LibTorch's optimizers give a parameter's state: its TensorImpl's address.
std::string optimizerStateKey(const torch::Tensor& param) {
  return c10::guts::to_string(param.unsafeGetTensorImpl());
}

// AdamW's state as plain tensors, "<parameter>/<field>" (step as an int64 scalar), so a checkpoint
// is data that model::unpickle checks, not a TorchScript archive (which LibTorch loads as a
// program, trusting its storages). Parameters that never stepped have no entries.
std::map<std::string, torch::Tensor> adamwState(torch::optim::AdamW& opt,
                                                const torch::nn::Module& predictor) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : predictor.named_parameters()) {
    const auto found = opt.state().find(optimizerStateKey(p.value()));
    if (found == opt.state().end()) continue;
    const auto& s = static_cast<const torch::optim::AdamWParamState&>(*found->second);
    out[p.key() + "/step"] = torch::tensor(s.step(), torch::kInt64);
    out[p.key() + "/exp_avg"] = s.exp_avg();
    out[p.key() + "/exp_avg_sq"] = s.exp_avg_sq();
    if (s.max_exp_avg_sq().defined()) out[p.key() + "/max_exp_avg_sq"] = s.max_exp_avg_sq();
  }
  return out;
}

// The inverse, checked as outside input: every entry names a parameter and a field, each state is
// whole, each moment has its parameter's shape and dtype, each step is a positive count.
void restoreAdamwState(torch::optim::AdamW& opt, const torch::nn::Module& predictor,
                       const std::map<std::string, torch::Tensor>& state,
                       const std::string& source) {
  const auto bad = [&](const std::string& why) {
    throw core::InputError("--resume: the optimizer state in " + source + " " + why);
  };
  const auto params = predictor.named_parameters();
  std::map<std::string, std::unique_ptr<torch::optim::AdamWParamState>> restored;
  std::set<const void*> storages;  // of the moments taken as they are
  for (const auto& [key, tensor] : state) {
    const size_t slash = key.rfind('/');
    const std::string name = key.substr(0, slash == std::string::npos ? 0 : slash),
                      field = key.substr(slash + 1);
    const torch::Tensor* param = slash == std::string::npos ? nullptr : params.find(name);
    if (!param) bad("names no parameter of this model: '" + key + "'");
    auto& s = restored[name];
    if (!s) s = std::make_unique<torch::optim::AdamWParamState>();
    if (field == "step") {
      if (tensor.scalar_type() != torch::kInt64 || tensor.dim() != 0 || tensor.item<int64_t>() < 1)
        bad("has a step that is not a positive int64 count: '" + key + "'");
      s->step(tensor.item<int64_t>());
      continue;
    }
    if (field != "exp_avg" && field != "exp_avg_sq" && field != "max_exp_avg_sq")
      bad("has an unknown field: '" + key + "'");
    if (tensor.sizes() != param->sizes() || tensor.scalar_type() != param->scalar_type())
      bad("has '" + key + "' of shape " + c10::str(tensor.sizes()) + " " +
          std::string(c10::toString(tensor.scalar_type())) + ", its parameter is " +
          c10::str(param->sizes()) + " " + std::string(c10::toString(param->scalar_type())));
    // AdamW updates it in place, so it must overlap neither itself nor another entry; the
    // checkpoint's own tensor serves where it does not (a copy would add to resume's peak).
    const bool alone = tensor.is_contiguous() && storages.insert(tensor.storage().data()).second;
    torch::Tensor own = alone ? tensor : tensor.clone();
    if (field == "exp_avg")
      s->exp_avg(own);
    else if (field == "exp_avg_sq")
      s->exp_avg_sq(own);
    else
      s->max_exp_avg_sq(own);
  }
  opt.state().clear();
  for (auto& [name, s] : restored) {
    if (s->step() == 0 || !s->exp_avg().defined() || !s->exp_avg_sq().defined())
      bad("holds part of the state of '" + name + "' (step, exp_avg and exp_avg_sq go together)");
    opt.state()[optimizerStateKey(params[name])] = std::move(s);
  }
}

void writePlots(const fs::path& out_dir, const std::vector<EpochRecord>& history) {
  core::PlotSeries total{"train total", {}, {}}, mse{"train MSE", {}, {}},
      occ{"train occupancy BCE", {}, {}}, val{"val total", {}, {}};
  for (const auto& r : history) {
    for (auto* s : {&total, &mse, &occ, &val}) s->x.push_back(r.epoch);
    total.y.push_back(r.train_loss);
    mse.y.push_back(r.train_mse);
    occ.y.push_back(r.train_occupancy);
    val.y.push_back(r.val_loss);
  }
  core::writePng(out_dir / "loss.png",
                 core::linePlot({total, mse, occ, val}, "waypoint predictor loss", "epoch"));
}

nlohmann::json recordJson(const EpochRecord& r) {
  nlohmann::json j = r.val;
  j.update({{"epoch", r.epoch},
            {"train_loss", r.train_loss},
            {"train_mse", r.train_mse},
            {"train_occupancy", r.train_occupancy},
            {"val_loss", r.val_loss},
            {"seconds", r.seconds}});
  return j;
}

EpochRecord recordFromJson(const nlohmann::json& j) {
  EpochRecord r;
  j.at("epoch").get_to(r.epoch);
  j.at("train_loss").get_to(r.train_loss);
  j.at("train_mse").get_to(r.train_mse);
  j.at("train_occupancy").get_to(r.train_occupancy);
  j.at("val_loss").get_to(r.val_loss);
  j.get_to(r.val);
  j.at("seconds").get_to(r.seconds);
  return r;
}

// metrics.jsonl (one line per epoch, atomically replaced) and loss.png.
void writeHistory(const fs::path& out_dir, const std::vector<EpochRecord>& history) {
  std::string lines;
  for (const auto& r : history) lines += recordJson(r).dump() + "\n";
  core::writeFileAtomic(out_dir / "metrics.jsonl", lines);
  writePlots(out_dir, history);
}

// The training samples of one or more splits (train_data, then extra_train_data) as one index
// range: sample i of the whole is sample i - offset of the split it falls in.
class TrainSplits {
 public:
  TrainSplits(const std::vector<std::string>& files, const std::vector<fs::path>& caches) {
    for (size_t k = 0; k < files.size(); ++k) {
      offsets_.push_back(size_);
      readers_.push_back(std::make_unique<data::WaypointReader>(files[k]));
      features_.push_back(std::make_unique<FeatureCache>(caches[k]));
      size_ += readers_.back()->size();
    }
  }
  int64_t size() const { return size_; }

  /// Features and targets of `indices`, grouped by split (the order inside a batch does not
  /// change its loss); one split reads exactly as before.
  std::pair<model::ViewFeatures, TargetBatch> read(const std::vector<int64_t>& indices,
                                                   const model::PredictorOptions& shapes) const {
    std::vector<std::vector<int64_t>> local(readers_.size());
    for (const int64_t i : indices) {
      const size_t k = static_cast<size_t>(std::upper_bound(offsets_.begin(), offsets_.end(), i) -
                                           offsets_.begin()) -
                       1;
      local[k].push_back(i - offsets_[k]);
    }
    std::vector<torch::Tensor> rgb, depth, target, occupancy;
    for (size_t k = 0; k < readers_.size(); ++k) {
      if (local[k].empty()) continue;
      const auto f = features_[k]->read(local[k], shapes);
      const auto t = readTargetBatch(*readers_[k], local[k], /*with_eval_samples=*/false);
      if (f.rgb.defined()) rgb.push_back(f.rgb);
      depth.push_back(f.depth);
      target.push_back(t.target);
      occupancy.push_back(t.occupancy);
    }
    model::ViewFeatures f;
    f.depth = depth.size() == 1 ? depth[0] : torch::cat(depth);
    if (!rgb.empty()) f.rgb = rgb.size() == 1 ? rgb[0] : torch::cat(rgb);
    TargetBatch t;
    t.target = target.size() == 1 ? target[0] : torch::cat(target);
    t.occupancy = occupancy.size() == 1 ? occupancy[0] : torch::cat(occupancy);
    return {f, t};
  }

 private:
  std::vector<std::unique_ptr<data::WaypointReader>> readers_;
  std::vector<std::unique_ptr<FeatureCache>> features_;
  std::vector<int64_t> offsets_;
  int64_t size_ = 0;
};

// The rig a checkpoint records: the training data's, or, with several training rigs, all of them
// as a JSON list (model::adaptRig reads either).
std::string checkpointRigJson(const TrainConfig& config) {
  const data::WaypointReader a(config.train_data), b(config.val_data);
  if (a.rig() != b.rig())
    throw core::InputError("train and val data were rendered with different camera rigs");
  std::vector<std::string> rigs{a.rig().toJson()};
  for (const auto& extra : config.extra_train_data) {
    const auto r = data::WaypointReader(extra).rig().toJson();
    if (std::find(rigs.begin(), rigs.end(), r) == rigs.end()) rigs.push_back(r);
  }
  if (rigs.size() == 1) return rigs[0];
  std::string list = "[";
  for (size_t i = 0; i < rigs.size(); ++i) list += (i ? ", " : "") + rigs[i];
  return list + "]";
}

struct FeatureCaches {
  std::vector<fs::path> train;  ///< train_data's, then each extra_train_data's
  fs::path val;
};

// The frozen encoders' features of every split, cached in HDF5. The leader fills the caches; the
// other ranks wait, then find and reuse them.
FeatureCaches ensureFeatureCaches(const model::WaypointModel& model, const TrainConfig& config,
                                  const Distributed& dist) {
  const fs::path cache_dir = config.cache_dir.empty() ? defaultFeatureCacheDir(config.train_data)
                                                      : fs::path(config.cache_dir);
  if (!dist.leader()) dist.barrier();
  FeatureCaches caches;
  caches.train.push_back(
      ensureFeatureCache(model, config.train_data, cache_dir, config.feature_batch));
  // Each extra split caches beside its own file (two splits' caches in one folder would share
  // a name when their files do, train.h5 and train.h5).
  for (const auto& extra : config.extra_train_data)
    caches.train.push_back(ensureFeatureCache(
        model, extra, config.cache_dir.empty() ? defaultFeatureCacheDir(extra) : cache_dir,
        config.feature_batch));
  caches.val = ensureFeatureCache(model, config.val_data, cache_dir, config.feature_batch);
  if (dist.leader()) dist.barrier();
  return caches;
}

// Where a run stands: the epochs done and the best value so far.
struct TrainingState {
  std::vector<EpochRecord> history;
  int first_epoch = 1;
  double best = 0;
  bool have_best = false;
};

// --resume: the predictor and AdamW state of checkpoints/latest.pt and the epochs before it.
TrainingState resumeFromLatest(const model::WaypointModelConfig& model_config,
                               const TrainConfig& config, const std::string& encoder_hash,
                               model::WaypointPredictor& predictor, torch::optim::AdamW& optimizer,
                               const fs::path& out_dir) {
  const std::string latest = (out_dir / "checkpoints" / "latest.pt").string();
  const model::Checkpoint c = model::loadCheckpoint(latest);
  if (c.format_version < 2)
    throw core::InputError(
        "--resume: " + latest + " was written by an older SmartWay (checkpoint format v" +
        std::to_string(c.format_version) +
        "), whose optimizer state is a TorchScript archive this version does not load; "
        "start the run afresh in a new folder (the checkpoint still evaluates and exports)");
  const auto stored = model::modelConfigOf(c);
  if (stored.fusion != model_config.fusion || stored.rgb_encoder != model_config.rgb_encoder)
    throw core::InputError("--resume: " + latest + " holds another architecture");
  if (c.encoder_hash != encoder_hash)
    throw core::InputError("--resume: the encoders' weights differ from the checkpoint's");
  model::loadStateDict(*predictor, c.predictor);
  restoreAdamwState(optimizer, *predictor, c.optimizer, latest);
  TrainingState state;
  state.first_epoch = c.epoch + 1;
  state.best = c.best_value;
  state.have_best = true;
  // The epochs before the checkpoint's from metrics.jsonl, its own from the checkpoint: a kill
  // between the checkpoint's rename and metrics.jsonl's leaves the file one epoch behind.
  core::readJsonl(out_dir / "metrics.jsonl", "an epoch record", [&](const nlohmann::json& j, int) {
    const auto r = recordFromJson(j);
    if (r.epoch < c.epoch) state.history.push_back(r);
  });
  try {
    state.history.push_back(recordFromJson(nlohmann::json::parse(c.metrics_json)));
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError("--resume: " + latest + " holds no epoch record: " + e.what());
  }
  writeHistory(out_dir, state.history);
  spdlog::info("resuming after epoch {} ({} = {:.4f})", c.epoch,
               core::enumName(kBestMetricNames, config.best_metric), state.best);
  return state;
}

// One optimizer step on this rank's shard [lo, hi) of the global batch [b0, b1) of `order`:
// forward, loss, backward, the gradients summed over the ranks, AdamW. Adds the batch's share of
// the epoch's losses to `rec`.
void trainStep(model::WaypointPredictor& predictor, torch::optim::AdamW& optimizer,
               const TrainSplits& train_set, const std::vector<int64_t>& order, int64_t b0,
               int64_t b1, const TrainConfig& config, model::Precision head,
               const Distributed& dist, EpochRecord& rec, int64_t step) {
  const int64_t n = train_set.size();
  const int64_t len = b1 - b0;
  const int64_t lo = b0 + len * dist.rank() / dist.world(),
                hi = b0 + len * (dist.rank() + 1) / dist.world();
  const std::vector<int64_t> idx(order.begin() + lo, order.begin() + hi);
  const bool blocked_loss = config.loss.occupancy_loss == OccupancyLoss::kBlocked;
  optimizer.zero_grad();           // every step (WZ never called it)
  auto parts = torch::zeros({3});  // total, mse, occupancy of this shard
  if (!idx.empty()) {
    const auto [feats, batch] = train_set.read(idx, predictor->options);
    double blocked = -1;
    if (dist.active() && blocked_loss) {
      auto count = (1.0 - batch.occupancy).sum().reshape({1});
      dist.allreduceSum({count});
      blocked = count.item<double>();
    }
    const auto logits = model::predictLogits(predictor, feats, head);
    const auto loss =
        waypointLoss(logits, batch.target, batch.occupancy, config.loss, len, blocked);
    loss.total.backward();
    parts = torch::stack({loss.total, loss.mse, loss.occupancy}).detach();
  } else if (dist.active() && blocked_loss) {
    auto count = torch::zeros({1});
    dist.allreduceSum({count});  // join the collective the other ranks make
  }
  if (dist.active()) {
    std::vector<torch::Tensor> grads;
    for (auto& p : predictor->parameters()) {
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      grads.push_back(p.grad());
    }
    grads.push_back(parts);
    dist.allreduceSum(grads);
  }
  const double total = parts[0].item<double>();
  if (!std::isfinite(total))
    throw std::runtime_error("loss is " + std::to_string(total) + " at epoch " +
                             std::to_string(rec.epoch) + " step " + std::to_string(step) +
                             "; no checkpoint was written (lower lr?)");
  optimizer.step();
  const double w = static_cast<double>(len) / n;
  rec.train_loss += total * w;
  rec.train_mse += parts[1].item<double>() * w;
  rec.train_occupancy += parts[2].item<double>() * w;
}

// The training half of an epoch: a shuffled pass over the training samples.
EpochRecord trainEpoch(int epoch, model::WaypointPredictor& predictor,
                       torch::optim::AdamW& optimizer, const TrainSplits& train_set,
                       const TrainConfig& config, model::Precision head, const Distributed& dist,
                       core::Progress& progress) {
  const int64_t n = train_set.size();
  const int64_t steps = (n + config.batch_size - 1) / config.batch_size;
  // Everything random in an epoch derives from (seed, epoch): resuming replays it exactly.
  torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
  std::mt19937_64 rng(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
  auto order = range(0, n);
  std::shuffle(order.begin(), order.end(), rng);
  predictor->train();
  EpochRecord rec;
  rec.epoch = epoch;
  for (int64_t s = 0; s < steps; ++s) {
    const int64_t b0 = s * config.batch_size,
                  b1 = std::min<int64_t>(n, (s + 1) * config.batch_size);
    trainStep(predictor, optimizer, train_set, order, b0, b1, config, head, dist, rec, s);
    progress.advance();
  }
  return rec;
}

// The validation half: loss and waypoint metrics on val_data (the leader only).
void validateEpoch(model::WaypointPredictor& predictor,
                   const model::WaypointModelConfig& model_config, const TrainConfig& config,
                   const fs::path& val_cache, EpochRecord& rec) {
  PredictorEvalOptions val_options;
  val_options.nms = model_config.nms;
  val_options.head = model_config.precision.head;
  val_options.protocol =
      config.cwp_compat_metrics ? EvalProtocol::kCwpCompat : EvalProtocol::kDefault;
  val_options.batch_size = config.batch_size;
  val_options.loss = &config.loss;
  const auto val = evaluatePredictor(predictor, config.val_data, val_cache, val_options);
  rec.val = val.metrics;
  rec.val_loss = val.mean_loss;
}

// The epoch's checkpoint: lands as best.pt (a hard link: the same bytes, no second write) before
// it lands as latest.pt, so a kill in between leaves latest.pt one epoch behind, and the resume
// replays that epoch exactly, rather than a latest.pt that is ahead of a stale best.pt.
void writeEpochCheckpoint(const fs::path& ckpt_dir, const model::Checkpoint& checkpoint,
                          bool improved) {
  const fs::path next = ckpt_dir / ".next.pt";
  model::saveCheckpoint(next, checkpoint);
  if (improved) {
    const fs::path link = ckpt_dir / ".best.pt.link";
    fs::remove(link);
    fs::create_hard_link(next, link);
    fs::rename(link, ckpt_dir / "best.pt");
    core::killPoint("renamed:best.pt");
  }
  fs::rename(next, ckpt_dir / "latest.pt");
  core::killPoint("renamed:latest.pt");
}

}  // namespace

std::vector<EpochRecord> trainWaypointPredictor(const model::WaypointModelConfig& model_config,
                                                const std::string& model_yaml,
                                                const TrainConfig& config, const fs::path& out_dir,
                                                bool resume, const Distributed& dist) {
  const fs::path ckpt_dir = out_dir / "checkpoints";
  const std::string rig_json = checkpointRigJson(config);
  auto model = model::buildSeededModel(model_config, config.seed);
  const std::string encoder_hash = model::encoderWeightsHash(*model);
  const FeatureCaches caches = ensureFeatureCaches(*model, config, dist);
  auto& predictor = model->predictor();
  // precision.head bf16: bf16 compute (autocast) over the fp32 master weights AdamW updates.
  const model::Precision head = model_config.precision.head;
  torch::optim::AdamW optimizer(
      predictor->parameters(),
      torch::optim::AdamWOptions(config.lr).weight_decay(config.weight_decay));
  TrainingState state;
  if (resume && fs::exists(ckpt_dir / "latest.pt")) {
    state = resumeFromLatest(model_config, config, encoder_hash, predictor, optimizer, out_dir);
    core::releaseFreedHeap();  // the checkpoint's copy of the weights, loaded into the model
  }
  std::vector<std::string> train_files{config.train_data};
  train_files.insert(train_files.end(), config.extra_train_data.begin(),
                     config.extra_train_data.end());
  const TrainSplits train_set(train_files, caches.train);
  const int64_t n = train_set.size();
  if (n == 0) throw core::InputError("no training samples in " + config.train_data);
  const int64_t steps = (n + config.batch_size - 1) / config.batch_size;
  core::Progress progress("train_waypoint",
                          static_cast<int64_t>(config.epochs - state.first_epoch + 1) * steps,
                          "step", 5.0);
  for (int epoch = state.first_epoch; epoch <= config.epochs; ++epoch) {
    const auto t0 = core::SteadyClock::now();
    EpochRecord rec =
        trainEpoch(epoch, predictor, optimizer, train_set, config, head, dist, progress);
    if (!dist.leader()) {  // the leader validates and writes the run folder
      dist.barrier();
      continue;
    }
    validateEpoch(predictor, model_config, config, caches.val, rec);
    rec.seconds = core::secondsSince(t0);
    state.history.push_back(rec);
    spdlog::info(
        "epoch {}: train {:.4f} (mse {:.4f}, occ {:.4f}) val {:.4f} | %Open {:.2f} d_C {:.3f} d_H "
        "{:.3f} |Delta| {:.2f}",
        epoch, rec.train_loss, rec.train_mse, rec.train_occupancy, rec.val_loss, rec.val.open_pct,
        rec.val.chamfer, rec.val.hausdorff, rec.val.num_delta_abs);
    const double value = metricValue(config.best_metric, rec);
    const bool improved = !state.have_best || betterMetric(config.best_metric, value, state.best);
    if (improved) {
      state.best = value;
      state.have_best = true;
    }
    if (epoch % config.checkpoint_every != 0 && epoch != config.epochs && !improved) {
      // No checkpoint this epoch: metrics.jsonl keeps only epochs a resume can restart from.
      dist.barrier();
      continue;
    }
    writeEpochCheckpoint(ckpt_dir,
                         {model_yaml, epoch, model::stateDict(*predictor),
                          adamwState(optimizer, *predictor), encoder_hash, recordJson(rec).dump(),
                          state.best, static_cast<int64_t>(config.seed), rig_json},
                         improved);
    writeHistory(out_dir, state.history);
    dist.barrier();
  }
  return state.history;
}

}  // namespace smartway::train
