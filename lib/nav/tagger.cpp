#include "nav/tagger.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "model/parallel.h"
#include "model/torch_archive.h"
#include "nav/scene_assets.h"
#include "sim/scene.h"

namespace smartway::nav {
namespace fs = std::filesystem;

TaggerConfig TaggerConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  TaggerConfig c;
  c.type = s.getEnum("type", c.type, kTaggerTypeNames);
  c.max_tags = s.getInt("max_tags", c.max_tags, Bounds::between(0, 50));
  c.image_px = s.getInt("image_px", c.image_px, Bounds::between(16, 1024));
  c.model = s.getString("model", "");
  c.labels = s.getString("labels", "");
  c.input_px = s.getInt("input_px", c.input_px, Bounds::between(16, 2048));
  c.threshold = s.getDouble("threshold", c.threshold, Bounds::between(0, 1));
  c.thresholds = s.getString("thresholds", "");
  c.delete_list = s.getString("delete", "");
  c.order = s.getEnum("order", c.order, kTagOrderNames);
  if (c.type == TaggerType::kTorchscript && c.model.empty())
    s.fail("model", "the torchscript tagger needs its .pt file");
  if (c.type == TaggerType::kTorchscript && c.labels.empty())
    s.fail("labels", "the torchscript tagger needs its label list (one per line)");
  return c;
}

namespace {

class NoTagger : public Tagger {
 public:
  std::string name() const override { return "none"; }
  std::vector<std::string> tags(const TagView&) const override { return {}; }
};

class SemanticTagger : public Tagger {
 public:
  explicit SemanticTagger(TaggerConfig c) : c_(std::move(c)) {}
  std::string name() const override { return "semantic"; }
  std::vector<std::string> tags(const TagView& v) const override {
    if (!v.scene)
      throw core::InputError(
          "the semantic tagger needs the simulator's semantic render; on a robot use tagger type "
          "torchscript (a tagging model) or none");
    const auto& names = sim::categoryNames();
    const auto sem = v.scene->renderer->renderSemantic(
        v.pose, core::CameraSpec{c_.image_px, c_.image_px, v.hfov_deg});
    std::vector<int> area(names.size(), 0);
    for (int id : sem.category.data)
      if (id > 0 && id < static_cast<int>(area.size())) ++area[static_cast<size_t>(id)];
    std::vector<int> ids;
    for (size_t id = 0; id < area.size(); ++id)
      if (area[id] > 0 && !sim::isStructureCategory(names[id])) ids.push_back(static_cast<int>(id));
    std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) { return area[a] > area[b]; });
    std::vector<std::string> out;
    for (size_t k = 0; k < ids.size() && (c_.max_tags == 0 || static_cast<int>(k) < c_.max_tags);
         ++k)
      out.push_back(names[ids[k]]);
    return out;
  }

 private:
  TaggerConfig c_;
};

class TorchScriptTagger : public Tagger {
 public:
  explicit TorchScriptTagger(TaggerConfig c) : c_(std::move(c)) {
    labels_ = lines(c_.labels, "tagger.labels");
    if (labels_.empty()) throw core::InputError("tagger.labels: " + c_.labels + " lists no labels");
    thresholds_.assign(labels_.size(), static_cast<float>(c_.threshold));
    if (!c_.thresholds.empty()) {
      const auto t = lines(c_.thresholds, "tagger.thresholds");
      if (t.size() > labels_.size())
        throw core::InputError("tagger.thresholds: " + c_.thresholds + " has " +
                               std::to_string(t.size()) + " lines for " +
                               std::to_string(labels_.size()) + " labels");
      for (size_t i = 0; i < t.size(); ++i) {
        char* end = nullptr;
        const double value = std::strtod(t[i].c_str(), &end);
        thresholds_[i] = static_cast<float>(value);
        if (end == t[i].c_str() || *end != '\0' || !(value >= 0 && value <= 1))
          throw core::InputError("tagger.thresholds: " + c_.thresholds + " line " +
                                 std::to_string(i + 1) + " is not a number in [0, 1]: " + t[i]);
      }
    }
    deleted_.assign(labels_.size(), false);
    if (!c_.delete_list.empty())
      for (const auto& name : lines(c_.delete_list, "tagger.delete")) {
        const auto it = std::find(labels_.begin(), labels_.end(), name);
        if (it == labels_.end())
          throw core::InputError("tagger.delete: " + name + " is not in " + c_.labels);
        deleted_[static_cast<size_t>(it - labels_.begin())] = true;
      }
    // A TorchScript model is a program: only trusted files belong here. The archive check still
    // stops a corrupt or truncated file from making LibTorch allocate what it claims.
    // The model is loaded from the bytes checked (one read, and no other file can come between).
    if (!fs::exists(c_.model)) throw core::InputError("tagger.model: " + c_.model + " not found");
    const std::string bytes = core::readFile(c_.model);
    model::checkTorchArchive(bytes, "tagger.model " + c_.model);
    try {
      std::istringstream in_bytes(bytes);
      module_ = torch::jit::load(in_bytes);
    } catch (const c10::Error& e) {
      throw core::InputError("tagger.model: cannot load " + c_.model +
                             " as TorchScript: " + e.what_without_backtrace());
    }
    module_.eval();
    // One dry run: a model whose output does not match the label list fails here, not mid-run.
    const auto n = logits(torch::zeros({1, 3, c_.input_px, c_.input_px})).size(0);
    if (n != static_cast<int64_t>(labels_.size()))
      throw core::InputError("tagger: " + c_.model + " outputs " + std::to_string(n) +
                             " scores but " + c_.labels + " lists " +
                             std::to_string(labels_.size()) + " labels");
  }
  std::string name() const override { return "torchscript"; }
  bool needsImage() const override { return true; }
  std::vector<std::string> tags(const TagView& v) const override {
    if (!v.image || v.image->empty() || v.image->channels != 3)
      throw core::InputError("the torchscript tagger needs the candidate's RGB image");
    const auto& im = *v.image;
    auto x = torch::from_blob(const_cast<uint8_t*>(im.data.data()), {1, im.height, im.width, 3},
                              torch::kUInt8)
                 .permute({0, 3, 1, 2})
                 .to(torch::kFloat32)
                 .div(255.0);
    x = torch::nn::functional::interpolate(x,
                                           torch::nn::functional::InterpolateFuncOptions()
                                               .size(std::vector<int64_t>{c_.input_px, c_.input_px})
                                               .mode(torch::kBilinear)
                                               .align_corners(false));
    const auto mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({1, 3, 1, 1});
    const auto stdev = torch::tensor({0.229f, 0.224f, 0.225f}).view({1, 3, 1, 1});
    const auto scores = torch::sigmoid(logits((x - mean) / stdev));
    std::vector<std::pair<float, int>> kept;
    const auto acc = scores.accessor<float, 1>();
    for (int i = 0; i < acc.size(0); ++i) {
      const auto k = static_cast<size_t>(i);
      // RAM++: sigmoid(logits) > class_threshold, deleted tags zeroed, tag-list order.
      const bool over =
          c_.order == TagOrder::kLabelList ? acc[i] > thresholds_[k] : acc[i] >= thresholds_[k];
      if (over && !deleted_[k]) kept.push_back({acc[i], i});
    }
    if (c_.order == TagOrder::kScore)
      std::stable_sort(kept.begin(), kept.end(),
                       [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<std::string> out;
    for (size_t k = 0; k < kept.size() && (c_.max_tags == 0 || static_cast<int>(k) < c_.max_tags);
         ++k)
      out.push_back(labels_[static_cast<size_t>(kept[k].second)]);
    return out;
  }

 private:
  torch::Tensor logits(const torch::Tensor& x) const {
    // eval_vln's workers tag beside the predictor service: an idle OpenMP pool left on a worker's
    // thread would make libgomp sleep between the service's regions (model/parallel.h). Released
    // after the forward and the preprocessing before it, the last of a tag's multi-thread work.
    const struct PoolRelease {
      ~PoolRelease() { model::releaseCallingThreadPool(); }
    } release;
    std::lock_guard<std::mutex> lock(mutex_);
    torch::NoGradGuard no_grad;
    torch::jit::IValue y;
    try {
      y = module_.forward({x});
    } catch (const c10::Error& e) {
      throw core::InputError("tagger: " + c_.model + " failed on a [1, 3, " +
                             std::to_string(c_.input_px) + ", " + std::to_string(c_.input_px) +
                             "] image: " + e.what_without_backtrace());
    }
    if (y.isTuple()) y = y.toTuple()->elements().at(0);
    if (!y.isTensor())
      throw core::InputError("tagger: " + c_.model +
                             " returns neither a tensor nor a tuple of tensors");
    auto t = y.toTensor().to(torch::kFloat32).contiguous();
    if (t.dim() == 2 && t.size(0) == 1) t = t[0];
    if (t.dim() != 1)
      throw core::InputError("tagger: " + c_.model + " returns a tensor of " +
                             std::to_string(t.dim()) + " dims, not [1, L]");
    return t;
  }

  static std::vector<std::string> lines(const std::string& file, const std::string& key) {
    std::ifstream in(file);
    if (!in) throw core::InputError(key + ": cannot read " + file);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) {
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (!line.empty()) out.push_back(line);
    }
    return out;
  }

  TaggerConfig c_;
  std::vector<std::string> labels_;
  std::vector<float> thresholds_;  ///< float32, as RAM++ compares them
  std::vector<bool> deleted_;
  mutable torch::jit::script::Module module_;
  mutable std::mutex mutex_;
};

}  // namespace

std::unique_ptr<Tagger> makeTagger(const TaggerConfig& c) {
  switch (c.type) {
    case TaggerType::kNone: return std::make_unique<NoTagger>();
    case TaggerType::kTorchscript: return std::make_unique<TorchScriptTagger>(c);
    case TaggerType::kSemantic: break;
  }
  return std::make_unique<SemanticTagger>(c);
}

}  // namespace smartway::nav
