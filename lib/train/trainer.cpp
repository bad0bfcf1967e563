#include "train/trainer.h"

#include <spdlog/spdlog.h>
#include <ATen/autocast_mode.h>
#include <torch/torch.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/plot.h"
#include "core/progress.h"
#include "data/waypoint_store.h"
#include "eval/metrics_json.h"
#include "model/nms.h"
#include "model/weights.h"
#include "train/feature_cache.h"

namespace smartway::train {
namespace fs = std::filesystem;

TrainConfig TrainConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  TrainConfig c;
  c.train_data = s.requireString("train_data");
  c.val_data = s.requireString("val_data");
  c.cache_dir = s.getString("cache_dir", "");
  c.epochs = s.getInt("epochs", c.epochs, Bounds::between(1, 100000));
  c.batch_size = s.getInt("batch_size", c.batch_size, Bounds::between(1, 65536));
  c.lr = s.getDouble("lr", c.lr, Bounds::positive());
  c.weight_decay = s.getDouble("weight_decay", c.weight_decay, Bounds::atLeast(0));
  c.occupancy_weight = s.getDouble("occupancy_weight", c.occupancy_weight, Bounds::atLeast(0));
  c.occupancy_loss = s.getChoice("occupancy_loss", c.occupancy_loss, {"all", "blocked", "none"});
  c.best_metric = s.getChoice("best_metric", c.best_metric,
                              {"open_pct", "chamfer", "hausdorff", "wayscore", "num_delta_abs", "val_loss"});
  c.cwp_compat_metrics = s.getBool("cwp_compat_metrics", c.cwp_compat_metrics);
  c.seed = static_cast<uint64_t>(s.getInt("seed", 0, Bounds::atLeast(0)));
  c.feature_batch = s.getInt("feature_batch", c.feature_batch, Bounds::between(1, 1024));
  c.checkpoint_every = s.getInt("checkpoint_every", c.checkpoint_every, Bounds::between(1, 100000));
  for (const auto* path : {&c.train_data, &c.val_data})
    if (!fs::exists(*path)) s.fail(path == &c.train_data ? "train_data" : "val_data", "file not found: " + *path);
  return c;
}

LossParts waypointLoss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& occupancy,
                       const TrainConfig& config, int64_t global_batch, double global_blocked) {
  const double b = static_cast<double>(global_batch > 0 ? global_batch : logits.size(0));
  LossParts l;
  l.mse = (logits - target).pow(2).sum() / b / static_cast<double>(logits.size(1));
  if (config.occupancy_loss == "none" || config.occupancy_weight == 0) {
    l.occupancy = torch::zeros({}, logits.options());
  } else {
    const auto bce = torch::binary_cross_entropy_with_logits(logits, occupancy, {}, {}, at::Reduction::None);
    if (config.occupancy_loss == "all") {
      l.occupancy = bce.sum() / (b * static_cast<double>(logits[0].numel()));
    } else {  // only the cells the mask calls blocked: teach "not there" without pushing free cells up
      const auto blocked = 1.0 - occupancy;
      const double count = global_blocked >= 0 ? global_blocked : blocked.sum().item<double>();
      l.occupancy = (bce * blocked).sum() / std::max(1.0, count);
    }
  }
  l.total = l.mse + config.occupancy_weight * l.occupancy;
  return l;
}

bool betterMetric(const std::string& metric, double candidate, double best) {
  return (metric == "open_pct" || metric == "wayscore") ? candidate > best : candidate < best;
}

double metricValue(const std::string& metric, const EpochRecord& r) {
  if (metric == "open_pct") return r.val.open_pct;
  if (metric == "chamfer") return r.val.chamfer;
  if (metric == "hausdorff") return r.val.hausdorff;
  if (metric == "wayscore") return r.val.wayscore;
  if (metric == "num_delta_abs") return r.val.num_delta_abs;
  return r.val_loss;
}

// ---- checkpoints ------------------------------------------------------------------------------

constexpr const char* kCheckpointFormat = "smartway.waypoint_checkpoint.v1";

void saveCheckpoint(const fs::path& path, const Checkpoint& c) {
  c10::Dict<std::string, torch::Tensor> weights;
  for (const auto& [k, v] : c.predictor) weights.insert(k, v.detach().cpu().contiguous());
  c10::impl::GenericDict dict(c10::StringType::get(), c10::AnyType::get());
  dict.insert("format", std::string(kCheckpointFormat));
  dict.insert("model_config", c.model_yaml);
  dict.insert("epoch", static_cast<int64_t>(c.epoch));
  dict.insert("predictor", weights);
  const auto opt = torch::from_blob(const_cast<char*>(c.optimizer_state.data()),
                                    {static_cast<int64_t>(c.optimizer_state.size())}, torch::kUInt8).clone();
  dict.insert("optimizer", opt);
  dict.insert("encoder_hash", c.encoder_hash);
  dict.insert("metrics", c.metrics_json);
  dict.insert("best_value", c.best_value);
  dict.insert("seed", c.seed);
  const auto bytes = torch::pickle_save(dict);
  core::writeFileAtomic(path, std::string_view(bytes.data(), bytes.size()));
}

Checkpoint loadCheckpoint(const fs::path& path) {
  if (!fs::exists(path)) throw core::InputError("checkpoint not found: " + path.string());
  const std::string bytes = core::readFile(path);
  torch::IValue v;
  try {
    v = torch::pickle_load(std::vector<char>(bytes.begin(), bytes.end()));
  } catch (const std::exception&) {
    throw core::InputError("not a checkpoint (unreadable): " + path.string());
  }
  if (!v.isGenericDict()) throw core::InputError("not a SmartWay waypoint checkpoint: " + path.string());
  const auto d = v.toGenericDict();
  if (!d.contains("format") || d.at("format").toStringRef() != kCheckpointFormat)
    throw core::InputError("not a SmartWay waypoint checkpoint (format key): " + path.string());
  for (const char* key : {"model_config", "epoch", "predictor", "optimizer", "encoder_hash", "metrics", "best_value", "seed"})
    if (!d.contains(key)) throw core::InputError("checkpoint " + path.string() + " lacks '" + key + "' (written by another version?)");
  Checkpoint c;
  c.model_yaml = d.at("model_config").toStringRef();
  c.epoch = static_cast<int>(d.at("epoch").toInt());
  for (const auto& item : d.at("predictor").toGenericDict()) c.predictor[item.key().toStringRef()] = item.value().toTensor();
  const auto opt = d.at("optimizer").toTensor().contiguous();
  c.optimizer_state.assign(static_cast<const char*>(opt.data_ptr()), static_cast<size_t>(opt.numel()));
  c.encoder_hash = d.at("encoder_hash").toStringRef();
  c.metrics_json = d.at("metrics").toStringRef();
  c.best_value = d.at("best_value").toDouble();
  c.seed = d.at("seed").toInt();
  return c;
}

model::WaypointModelConfig modelConfigOf(const Checkpoint& c) {
  const auto cfg = core::Config::fromString(c.model_yaml, "checkpoint model_config");
  auto m = model::WaypointModelConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  return m;
}

std::unique_ptr<model::WaypointModel> buildSeededModel(const model::WaypointModelConfig& config, uint64_t seed) {
  torch::manual_seed(seed);
  return std::make_unique<model::WaypointModel>(config);
}

std::unique_ptr<model::WaypointModel> modelFromCheckpoint(const Checkpoint& c) {
  auto model = buildSeededModel(modelConfigOf(c), static_cast<uint64_t>(c.seed));
  if (encoderWeightsHash(*model) != c.encoder_hash)
    throw core::InputError("the encoder weights differ from those the checkpoint was trained on");
  model::loadStateDict(*model->predictor(), c.predictor);
  return model;
}

// ---- data ------------------------------------------------------------------------------------

namespace {
// bf16 compute over fp32 parameters (the master weights AdamW updates): CPU autocast runs
// linear / matmul in bfloat16 and keeps the rest in the inputs' dtype.
class Bf16Autocast {
 public:
  explicit Bf16Autocast(bool enabled) : enabled_(enabled) {
    if (!enabled_) return;
    previous_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_autocast_cpu_dtype(torch::kBFloat16);
    at::autocast::set_cpu_enabled(true);
  }
  ~Bf16Autocast() {
    if (!enabled_) return;
    at::autocast::set_cpu_enabled(false);
    at::autocast::set_autocast_cpu_dtype(previous_dtype_);
    at::autocast::clear_cache();
  }
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

 private:
  bool enabled_;
  at::ScalarType previous_dtype_ = torch::kBFloat16;
};

}  // namespace

torch::Tensor predictorLogits(model::WaypointPredictor& predictor, const model::ViewFeatures& feats, bool bf16) {
  const Bf16Autocast autocast(bf16);
  return model::predictLogits(predictor, feats);
}

eval::WaypointEvalSample evalSampleOf(const data::WaypointSample& s) {
  eval::WaypointEvalSample e;
  e.target = s.target;
  e.obstacle = s.obstacle;
  e.occupancy = s.occupancy;
  e.source = s.position;
  e.yaw = s.yaw;
  e.neighbours = s.neighbours;
  return e;
}

namespace {

struct Batch {
  torch::Tensor target, occupancy;
  std::vector<eval::WaypointEvalSample> eval;
};

Batch readTargets(const data::WaypointReader& reader, const std::vector<int64_t>& idx, bool for_eval) {
  const int64_t b = static_cast<int64_t>(idx.size());
  Batch out{torch::empty({b, 120, 12}), torch::empty({b, 120, 12}), {}};
  for (int64_t k = 0; k < b; ++k) {
    const auto s = reader.read(idx[k], false);
    std::copy(s.target.begin(), s.target.end(), out.target[k].data_ptr<float>());
    float* occ = out.occupancy[k].data_ptr<float>();
    for (int c = 0; c < data::kCells; ++c) occ[c] = s.occupancy[c];
    if (for_eval) out.eval.push_back(evalSampleOf(s));
  }
  return out;
}

std::vector<int64_t> range(int64_t from, int64_t to) {
  std::vector<int64_t> v;
  for (int64_t i = from; i < to; ++i) v.push_back(i);
  return v;
}

std::string optimizerBytes(torch::optim::AdamW& opt) {
  torch::serialize::OutputArchive archive;
  opt.save(archive);
  std::ostringstream ss;
  archive.save_to(ss);
  return ss.str();
}

void writePlots(const fs::path& out_dir, const std::vector<EpochRecord>& history) {
  core::PlotSeries total{"train total", {}, {}}, mse{"train MSE", {}, {}}, occ{"train occupancy BCE", {}, {}},
      val{"val total", {}, {}};
  for (const auto& r : history) {
    for (auto* s : {&total, &mse, &occ, &val}) s->x.push_back(r.epoch);
    total.y.push_back(r.train_loss), mse.y.push_back(r.train_mse), occ.y.push_back(r.train_occupancy);
    val.y.push_back(r.val_loss);
  }
  core::writePng(out_dir / "loss.png", core::linePlot({total, mse, occ, val}, "waypoint predictor loss", "epoch"));
}

nlohmann::json recordJson(const EpochRecord& r) {
  nlohmann::json j = eval::toJson(r.val);
  j.update({{"epoch", r.epoch}, {"train_loss", r.train_loss}, {"train_mse", r.train_mse},
            {"train_occupancy", r.train_occupancy}, {"val_loss", r.val_loss}, {"seconds", r.seconds}});
  return j;
}

EpochRecord recordFromJson(const nlohmann::json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch");
  r.train_loss = j.at("train_loss"), r.train_mse = j.at("train_mse"), r.train_occupancy = j.at("train_occupancy");
  r.val_loss = j.at("val_loss");
  r.val = eval::metricsFromJson(j);
  r.seconds = j.at("seconds");
  return r;
}

}  // namespace

eval::WaypointMetrics evaluatePredictor(model::WaypointPredictor& predictor, const model::NmsOptions& nms,
                                        const fs::path& dataset, const fs::path& cache_path, bool cwp_compat,
                                        int batch_size, double* mean_loss, const TrainConfig* loss_config,
                                        bool bf16_autocast) {
  const data::WaypointReader reader(dataset);
  const FeatureCache cache(cache_path);
  if (cache.size() != reader.size())
    throw core::InputError("feature cache " + cache_path.string() + " does not match " + dataset.string());
  torch::NoGradGuard no_grad;
  predictor->eval();
  eval::WaypointMetricsAccumulator acc(cwp_compat);
  double loss_sum = 0;
  for (int64_t start = 0; start < reader.size(); start += batch_size) {
    const auto idx = range(start, std::min<int64_t>(reader.size(), start + batch_size));
    const auto feats = cache.read(idx, predictor->options);
    auto batch = readTargets(reader, idx, true);
    const auto logits = predictorLogits(predictor, feats, bf16_autocast);
    if (loss_config) loss_sum += waypointLoss(logits, batch.target, batch.occupancy, *loss_config).total.item<double>() * idx.size();
    for (size_t k = 0; k < idx.size(); ++k) {
      const auto map = model::nmsMap(logits[static_cast<int64_t>(k)], nms).contiguous();
      std::copy(map.data_ptr<float>(), map.data_ptr<float>() + data::kCells, batch.eval[k].nms.begin());
      acc.add(batch.eval[k]);
    }
  }
  if (mean_loss) *mean_loss = reader.size() ? loss_sum / reader.size() : 0.0;
  return acc.result();
}

std::vector<EpochRecord> trainWaypointPredictor(const model::WaypointModelConfig& model_config,
                                                const std::string& model_yaml, const TrainConfig& config,
                                                const fs::path& out_dir, bool resume, const Distributed& dist) {
  const fs::path ckpt_dir = out_dir / "checkpoints";
  const fs::path cache_dir = config.cache_dir.empty() ? fs::path(config.train_data).parent_path() / "feature_cache"
                                                      : fs::path(config.cache_dir);
  auto model = buildSeededModel(model_config, config.seed);
  const std::string encoder_hash = encoderWeightsHash(*model);
  // The leader fills the caches; the others then find and reuse them.
  if (!dist.leader()) dist.barrier();
  const fs::path train_cache = ensureFeatureCache(*model, config.train_data, cache_dir, config.feature_batch);
  const fs::path val_cache = ensureFeatureCache(*model, config.val_data, cache_dir, config.feature_batch);
  if (dist.leader()) dist.barrier();
  {
    const data::WaypointReader a(config.train_data), b(config.val_data);
    if (data::rigToJson(a.rig()) != data::rigToJson(b.rig()))
      throw core::InputError("train and val data were rendered with different camera rigs");
  }
  auto& predictor = model->predictor();
  // predictor_bf16 trains with bf16 compute and fp32 master weights; checkpoints hold fp32.
  const bool bf16 = model_config.bf16_predictor;
  predictor->to(torch::kFloat);
  torch::optim::AdamW optimizer(predictor->parameters(),
                                torch::optim::AdamWOptions(config.lr).weight_decay(config.weight_decay));
  std::vector<EpochRecord> history;
  int first_epoch = 1;
  double best = 0;
  bool have_best = false;
  if (resume && fs::exists(ckpt_dir / "latest.pt")) {
    const Checkpoint c = loadCheckpoint(ckpt_dir / "latest.pt");
    if (modelConfigOf(c).predictorOptions().fusion() != model_config.predictorOptions().fusion() ||
        modelConfigOf(c).rgb_encoder != model_config.rgb_encoder)
      throw core::InputError("--resume: " + (ckpt_dir / "latest.pt").string() + " holds another architecture");
    if (c.encoder_hash != encoder_hash)
      throw core::InputError("--resume: the encoders' weights differ from the checkpoint's");
    model::loadStateDict(*predictor, c.predictor);
    std::istringstream ss(c.optimizer_state);
    torch::serialize::InputArchive archive;
    archive.load_from(ss);
    optimizer.load(archive);
    first_epoch = c.epoch + 1;
    best = c.best_value;
    have_best = true;
    std::ifstream lines(out_dir / "metrics.jsonl");
    for (std::string line; std::getline(lines, line);) {
      if (line.empty()) continue;
      const auto r = recordFromJson(nlohmann::json::parse(line));
      if (r.epoch <= c.epoch) history.push_back(r);
    }
    spdlog::info("resuming after epoch {} ({} = {:.4f})", c.epoch, config.best_metric, best);
  }
  const data::WaypointReader train_reader(config.train_data);
  const FeatureCache train_features(train_cache);
  const int64_t n = train_reader.size();
  if (n == 0) throw core::InputError("no training samples in " + config.train_data);
  const int64_t steps = (n + config.batch_size - 1) / config.batch_size;
  core::Progress progress("train_waypoint", static_cast<int64_t>(config.epochs - first_epoch + 1) * steps, "step", 5.0);
  for (int epoch = first_epoch; epoch <= config.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    // Everything random in an epoch derives from (seed, epoch): resuming replays it exactly.
    torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
    std::mt19937_64 rng(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
    auto order = range(0, n);
    std::shuffle(order.begin(), order.end(), rng);
    predictor->train();
    EpochRecord rec;
    rec.epoch = epoch;
    for (int64_t s = 0; s < steps; ++s) {
      const int64_t b0 = s * config.batch_size, b1 = std::min<int64_t>(n, (s + 1) * config.batch_size);
      // This rank's shard of the global batch (all of it in a single process).
      const int64_t len = b1 - b0;
      const int64_t lo = b0 + len * dist.rank() / dist.world(), hi = b0 + len * (dist.rank() + 1) / dist.world();
      const std::vector<int64_t> idx(order.begin() + lo, order.begin() + hi);
      optimizer.zero_grad();  // every step (WZ never called it)
      auto parts = torch::zeros({3});  // total, mse, occupancy of this shard
      if (!idx.empty()) {
        const auto feats = train_features.read(idx, predictor->options);
        const auto batch = readTargets(train_reader, idx, false);
        double blocked = -1;
        if (dist.active() && config.occupancy_loss == "blocked") {
          auto count = (1.0 - batch.occupancy).sum().reshape({1});
          dist.allreduceSum({count});
          blocked = count.item<double>();
        }
        const auto logits = predictorLogits(predictor, feats, bf16);
        const auto loss = waypointLoss(logits, batch.target, batch.occupancy, config, len, blocked);
        loss.total.backward();
        parts = torch::stack({loss.total, loss.mse, loss.occupancy}).detach();
      } else if (dist.active() && config.occupancy_loss == "blocked") {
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
        throw std::runtime_error("loss is " + std::to_string(total) + " at epoch " + std::to_string(epoch) + " step " +
                                 std::to_string(s) + "; no checkpoint was written (lower lr?)");
      optimizer.step();
      const double w = static_cast<double>(len) / n;
      rec.train_loss += total * w;
      rec.train_mse += parts[1].item<double>() * w;
      rec.train_occupancy += parts[2].item<double>() * w;
      progress.advance();
    }
    if (!dist.leader()) {  // the leader validates and writes the run folder
      dist.barrier();
      continue;
    }
    rec.val = evaluatePredictor(predictor, model_config.nms, config.val_data, val_cache, config.cwp_compat_metrics,
                                std::max(1, config.batch_size), &rec.val_loss, &config, bf16);
    rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    history.push_back(rec);
    spdlog::info("epoch {}: train {:.4f} (mse {:.4f}, occ {:.4f}) val {:.4f} | %Open {:.2f} d_C {:.3f} d_H {:.3f} |Delta| {:.2f}",
                 epoch, rec.train_loss, rec.train_mse, rec.train_occupancy, rec.val_loss, rec.val.open_pct,
                 rec.val.chamfer, rec.val.hausdorff, rec.val.num_delta_abs);
    const double value = metricValue(config.best_metric, rec);
    const bool improved = !have_best || betterMetric(config.best_metric, value, best);
    if (improved) best = value, have_best = true;
    if (epoch % config.checkpoint_every != 0 && epoch != config.epochs && !improved) {
      // No checkpoint this epoch: metrics.jsonl keeps only epochs a resume can restart from.
      dist.barrier();
      continue;
    }
    Checkpoint c{model_yaml, epoch, model::stateDict(*predictor), optimizerBytes(optimizer), encoder_hash,
                 recordJson(rec).dump(), best, static_cast<int64_t>(config.seed)};
    saveCheckpoint(ckpt_dir / "latest.pt", c);
    if (improved) {  // the same bytes: a hard link, renamed into place (atomic, no second write)
      const fs::path tmp = ckpt_dir / ".best.pt.link";
      fs::remove(tmp);
      fs::create_hard_link(ckpt_dir / "latest.pt", tmp);
      fs::rename(tmp, ckpt_dir / "best.pt");
    }
    std::string lines;
    for (const auto& r : history) lines += recordJson(r).dump() + "\n";
    core::writeFileAtomic(out_dir / "metrics.jsonl", lines);
    writePlots(out_dir, history);
    dist.barrier();
  }
  return history;
}

}  // namespace smartway::train
