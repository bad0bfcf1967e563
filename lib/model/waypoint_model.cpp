#include "model/waypoint_model.h"

#include <cstring>

#include <ATen/autocast_mode.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <vector>

#include "core/config.h"
#include "core/cpu.h"
#include "core/errors.h"
#include "core/hash.h"
#include "model/weights.h"

namespace smartway::model {

namespace {
// Why bf16 is not native here, and what emulating it costs, measured (bench_model, issue 24).
std::string emulatedBf16Cost(const core::CpuInfo& cpu) {
  if (cpu.bf16CappedByOnednn())
    return "this CPU has native bf16, but oneDNN may not use it (oneDNN " +
           cpu.onednn.isaWithCap() +
           "), so it emulates bf16: measured 3.6x slower than native and 2.2x slower than fp32 "
           "(SmartWay panorama 2.26-2.38 s against 0.65 s native and 1.02 s fp32, 1 thread, a "
           "Zen 5 EPYC with DNNL_MAX_CPU_ISA=AVX512_CORE); unset the variable for native bf16";
  return "this CPU has no native bf16 (no AVX512_BF16 or AMX-BF16), so oneDNN emulates it: "
         "measured 31x slower than fp32 (CWP panorama 68.8 s vs 2.2 s at 1 thread on an AVX2-only "
         "AMD EPYC)";
}

// bf16 that cannot run at all (core::CpuInfo::bf16_unrunnable).
std::string unrunnableBf16(const core::CpuInfo& cpu) {
  return "bf16 cannot run in this process: on a CPU with AVX-512, LibTorch hands its bf16 GEMMs "
         "and convolutions to oneDNN, and oneDNN runs " +
         cpu.onednn.isaWithCap() +
         ", below avx512_core, where it has no bf16 kernels (the run would stop at its first "
         "layer: \"could not create a primitive descriptor iterator\"). Use fp32 or auto, or "
         "raise the cap to AVX512_CORE_BF16 or above";
}
}  // namespace

PrecisionConfig PrecisionConfig::fromConfig(const core::ConfigSection& s) {
  return fromConfig(s, core::cpuInfo());
}

PrecisionConfig PrecisionConfig::fromConfig(const core::ConfigSection& s,
                                            const core::CpuInfo& cpu) {
  const std::string new_keys =
      "precision: {rgb: auto|fp32|bf16|int8, depth: auto|fp32|bf16, head: auto|fp32|bf16}";
  if (s.has("depth_bf16"))
    s.fail("depth_bf16", "was replaced by precision.depth (" + new_keys + ")");
  if (s.has("predictor_bf16"))
    s.fail("predictor_bf16", "was replaced by precision.head (" + new_keys + ")");
  std::optional<core::ConfigSection> p;
  try {
    p = s.section("precision");
  } catch (const core::ConfigError&) {
    s.fail("precision",
           "is a section now: " + new_keys + " (the old 'precision: bf16' is precision.rgb: bf16)");
  }
  PrecisionConfig c;
  c.allow_emulated = p->getBool("allow_emulated", false);
  const std::string native =
      cpu.bf16_unrunnable
          ? "bf16 cannot run (" + cpu.isa() + ", oneDNN " + cpu.onednn.isaWithCap() + ")"
      : cpu.native_bf16 ? "native bf16 (" + cpu.isa() + ", " + cpu.bf16_source + ")"
                        : "no native bf16 (" + cpu.isa() + ", " + cpu.bf16_source + ")";
  std::string reason;
  // `auto` or a precision; int8 quantizes Linear layers, which only DINOv2's blocks are.
  enum class Choice { kAuto, kFp32, kBf16, kInt8 };
  static constexpr core::EnumName<Choice> kRgbChoices[] = {{Choice::kAuto, "auto"},
                                                           {Choice::kFp32, "fp32"},
                                                           {Choice::kBf16, "bf16"},
                                                           {Choice::kInt8, "int8"}};
  static constexpr core::EnumName<Choice> kChoices[] = {
      {Choice::kAuto, "auto"}, {Choice::kFp32, "fp32"}, {Choice::kBf16, "bf16"}};
  auto read = [&](const char* key, const auto& choices, bool auto_bf16_if_native,
                  const char* why_fp32) {
    const Choice choice = p->getEnum(key, Choice::kAuto, choices);
    const std::string v = core::enumName(kRgbChoices, choice);
    Precision out = Precision::kFp32;
    if (choice == Choice::kInt8) {
      out = Precision::kInt8;
      reason += std::string(reason.empty() ? "" : "; ") + key +
                " int8 (asked; dynamic quantization, " + cpu.isa() + ")";
    } else if (choice == Choice::kAuto) {
      out = auto_bf16_if_native && cpu.bf16Fits() ? Precision::kBf16 : Precision::kFp32;
      reason += std::string(reason.empty() ? "" : "; ") + key + " auto -> " + precisionName(out) +
                " (" + (auto_bf16_if_native ? native : why_fp32) + ")";
    } else {
      out = choice == Choice::kBf16 ? Precision::kBf16 : Precision::kFp32;
      if (out == Precision::kBf16 && cpu.bf16_unrunnable) p->fail(key, unrunnableBf16(cpu));
      if (out == Precision::kBf16 && !cpu.native_bf16 && !c.allow_emulated)
        p->fail(key, "bf16: " + emulatedBf16Cost(cpu) +
                         ". Use fp32 or auto, or set precision.allow_emulated: true");
      reason += std::string(reason.empty() ? "" : "; ") + key + " " + v + " (asked" +
                (out == Precision::kBf16 && !cpu.native_bf16 ? ", emulated: allow_emulated" : "") +
                ")";
    }
    return out;
  };
  c.rgb = read("rgb", kRgbChoices, /*auto_bf16_if_native=*/true, "");
  c.depth = read("depth", kChoices, /*auto_bf16_if_native=*/false,
                 "GroupNorm in bf16 is slower and 11 % off");
  c.head =
      read("head", kChoices, /*auto_bf16_if_native=*/false, "training and Python parity stay fp32");
  c.reason = reason;
  return c;
}

namespace {

// int8 layers take and give fp32 (model/int8_linear.h).
torch::Dtype dtypeOf(Precision p) {
  return p == Precision::kBf16 ? torch::kBFloat16 : torch::kFloat;
}

// bf16 compute over fp32 parameters: CPU autocast runs linear / matmul in bfloat16 and keeps
// the rest in the inputs' dtype. The autocast state is thread-local in ATen.
class Bf16Autocast {
 public:
  explicit Bf16Autocast(bool enabled) : enabled_(enabled) {
    if (!enabled_) return;
    previous_enabled_ = at::autocast::is_cpu_enabled();
    previous_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_autocast_cpu_dtype(torch::kBFloat16);
    at::autocast::set_cpu_enabled(true);
  }
  ~Bf16Autocast() {
    if (!enabled_) return;
    at::autocast::set_cpu_enabled(previous_enabled_);
    at::autocast::set_autocast_cpu_dtype(previous_dtype_);
    if (!previous_enabled_) at::autocast::clear_cache();
  }
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

 private:
  bool enabled_;
  bool previous_enabled_ = false;
  at::ScalarType previous_dtype_ = torch::kBFloat16;
};
}  // namespace

WaypointModelConfig WaypointModelConfig::fromConfig(const core::ConfigSection& s) {
  WaypointModelConfig c;
  c.rgb_encoder = s.getEnum("rgb_encoder", c.rgb_encoder, kRgbEncoderNames);
  c.fusion = s.getEnum("fusion", c.fusion, kFusionNames);
  c.rgb_preprocess = s.getEnum("rgb_preprocess", RgbPreprocess::kDirect, kRgbPreprocessNames);
  const auto w = s.section("weights");
  c.rgb_weights = w.getString("rgb", "");
  c.depth_weights = w.getString("depth", "");
  c.predictor_weights = w.getString("predictor", "");
  c.random_init = s.getBool("random_init", c.random_init);
  c.precision = PrecisionConfig::fromConfig(s);
  c.dropout = s.getBool("dropout", c.dropout);
  c.nms = NmsOptions::fromConfig(s.section("nms"));
  c.input_adapter = s.getEnum("input_adapter", c.input_adapter, kInputAdapterNames);
  // Cross-field rules: which encoder each fusion needs.
  const bool has_rgb = c.rgb_encoder != RgbEncoder::kNone;
  if (c.fusion == Fusion::kDepthOnly && has_rgb)
    s.fail("rgb_encoder", "depth_only fusion takes rgb_encoder: none");
  if (c.fusion != Fusion::kDepthOnly && !has_rgb)
    s.fail("rgb_encoder", std::string(fusionName(c.fusion)) + " fusion needs an RGB encoder");
  if (c.fusion == Fusion::kCrossAttention && c.rgb_encoder == RgbEncoder::kResNet50)
    s.fail("fusion", "cross_attention fuses the 384-d DINOv2 CLS token; use a dinov2 rgb_encoder");
  try {
    c.checkPrecision();
  } catch (const core::InputError& e) {
    s.section("precision").fail("rgb", e.what());
  }
  return c;
}

void WaypointModelConfig::checkPrecision() const {
  if (precision.rgb == Precision::kInt8 &&
      (rgb_encoder == RgbEncoder::kResNet50 || rgb_encoder == RgbEncoder::kNone))
    throw core::InputError(
        std::string(
            "int8 quantizes the Linear layers of a DINOv2 rgb_encoder (dynamic quantization covers "
            "no convolutions); ") +
        rgbEncoderName(rgb_encoder) + " takes fp32, bf16 or auto");
}

PredictorOptions WaypointModelConfig::predictorOptions() const {
  PredictorOptions o;
  o.fusion(fusion).rgb_feature_dim(rgb_encoder == RgbEncoder::kResNet50 ? 2048 * 7 * 7 : 384);
  if (!dropout) o.hidden_dropout(0.0).attention_dropout(0.0).fusion_dropout(0.0);
  return o;
}

std::string WaypointModelConfig::describe() const {
  return std::string(rgbEncoderName(rgb_encoder)) + " / " + fusionName(fusion);
}

namespace {
// `frozen_resnet`: random weights start with identity residual blocks (zeroInitResidualBranches).
void loadOrInit(torch::nn::Module& module, const std::string& path, const std::string& what,
                bool random_init, const LoadOptions& options = {}, bool frozen_resnet = false) {
  if (path.empty() || !std::filesystem::exists(path)) {
    if (random_init) {
      if (frozen_resnet) zeroInitResidualBranches(module);
      return;
    }
    throw core::InputError(
        what + " weights " + (path.empty() ? "are not set" : "not found: " + path) +
        " (set model.weights." + what + ", or model.random_init: true for random weights)");
  }
  loadStateDict(module, path, options);
}
}  // namespace

namespace {
std::string hashOfWeights(const torch::nn::Module* rgb, const torch::nn::Module& depth) {
  core::Fnv1a64 h;
  auto mix = [&](const torch::nn::Module& m) {
    for (const auto& [name, t] : stateDict(m)) {
      const auto c = t.to(torch::kFloat).contiguous();
      h.add(name).add(c.data_ptr(), static_cast<size_t>(c.numel()) * sizeof(float));
    }
  };
  if (rgb) mix(*rgb);
  mix(depth);
  return h.hex();
}
}  // namespace

WaypointModel::WaypointModel(const WaypointModelConfig& config) : config_(config) {
  if (!config.precision.reason.empty()) spdlog::info("precision: {}", config.precision.reason);
  static std::once_flag blas_checked;  // once a process: the answer cannot change after load
  std::call_once(blas_checked, [] {
    if (const auto blas = core::blasInfo(); !blas.warning.empty()) spdlog::warn("{}", blas.warning);
  });
  if (config.rgb_encoder == RgbEncoder::kResNet50) {
    resnet_ = ResNet50();
    loadOrInit(*resnet_, config.rgb_weights, "rgb", config.random_init, {"", {"fc."}},
               /*frozen_resnet=*/true);
    rgb_ = resnet_.ptr();
  } else if (config.rgb_encoder != RgbEncoder::kNone) {
    dino_ = DinoV2(config.rgb_encoder == RgbEncoder::kDinoV2Vits14 ? DinoV2Options::vits14()
                                                                   : DinoV2Options::vits14_reg());
    loadOrInit(*dino_, config.rgb_weights, "rgb", config.random_init);
    rgb_ = dino_.ptr();
  }
  depth_ = DdppoDepthEncoder();
  // DD-PPO checkpoints keep the encoder under actor_critic.net.visual_encoder.
  loadOrInit(*depth_, config.depth_weights, "depth", config.random_init,
             {"actor_critic.net.visual_encoder.", {}}, true);
  predictor_ = WaypointPredictor(config.predictorOptions());
  // An unset predictor file is a fresh head (what training starts from); a set one must load.
  if (!config.predictor_weights.empty())
    loadOrInit(*predictor_, config.predictor_weights, "predictor", config.random_init,
               {"", smartwayUnusedKeys()});
  encoder_hash_ = hashOfWeights(rgb_.get(), *depth_);
  if (rgb_) {
    rgb_->to(dtypeOf(config.precision.rgb));
    rgb_->eval();
  }
  if (dino_ && config.precision.rgb == Precision::kInt8) dino_->quantizeInt8();
  depth_->to(dtypeOf(config.precision.depth));
  depth_->eval();
  predictor_->eval();  // fp32 weights whatever precision.head says (see Precision)
}

torch::Tensor hfDinov2Resize(const torch::Tensor& rgb_u8) {
  TORCH_CHECK(rgb_u8.dim() == 4 && rgb_u8.size(3) == 3 && rgb_u8.scalar_type() == torch::kUInt8,
              "hfDinov2Resize takes uint8 [N, H, W, 3], got ", rgb_u8.sizes());
  const auto src = rgb_u8.contiguous();
  const int n = static_cast<int>(src.size(0)), h = static_cast<int>(src.size(1)),
            w = static_cast<int>(src.size(2));
  // transformers' get_resize_output_image_size(shortest_edge=256): the long edge int(256 * long / short).
  const int rw = w <= h ? 256 : static_cast<int>(256.0 * w / h),
            rh = w <= h ? static_cast<int>(256.0 * h / w) : 256;
  auto out = torch::empty({n, 224, 224, 3}, torch::kUInt8);
  const size_t bytes = static_cast<size_t>(h) * w * 3;
  for (int i = 0; i < n; ++i) {
    core::ImageU8 view(w, h, 3);
    std::memcpy(view.data.data(), src.data_ptr<uint8_t>() + i * bytes, bytes);
    const auto cropped = core::centerCrop(core::resizeBicubicPillow(view, rw, rh), 224, 224);
    std::memcpy(out.data_ptr<uint8_t>() + static_cast<size_t>(i) * 224 * 224 * 3,
                cropped.data.data(), cropped.data.size());
  }
  return out;
}

namespace {
// `encode` on consecutive slices of `chunk` views, concatenated.
template <class Encode>
torch::Tensor inViewChunks(const torch::Tensor& views, int64_t chunk, Encode&& encode) {
  const int64_t n = views.size(0);
  if (n <= chunk) return encode(views);
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < n; i += chunk)
    parts.push_back(encode(views.slice(0, i, std::min(n, i + chunk))));
  return torch::cat(parts, 0);
}
}  // namespace

ViewFeatures WaypointModel::encode(const torch::Tensor& rgb_u8, const torch::Tensor& depth) const {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(depth.dim() == 4, "depth must be [B, V, H, W], got ", depth.sizes());
  const int64_t b = depth.size(0), v = depth.size(1);
  if (rgb_)
    TORCH_CHECK(
        rgb_u8.dim() == 5 && rgb_u8.size(0) == b && rgb_u8.size(1) == v && rgb_u8.size(4) == 3,
        "rgb must be uint8 [B, V, H, W, 3] matching depth, got ", rgb_u8.sizes());
  auto in = PanoramaTensors{
      rgb_ ? rgb_u8.reshape({b * v, rgb_u8.size(2), rgb_u8.size(3), 3}) : torch::Tensor(),
      depth.reshape({b * v, depth.size(2), depth.size(3)})};
  if (config_.input_adapter == InputAdapter::kResize)
    in = resizeToEncoderInput(in.rgb, in.depth, inputSize(),
                              config_.rgb_preprocess == RgbPreprocess::kDirect);
  // One panorama per encoder call (ours, issue 24). int8 Linear layers quantize each call's
  // input by its own range, so a panorama's features must not depend on which others share its
  // batch (eval_vln's service batches whatever the workers sent). And two panoramas' activations
  // pass 32 MB, glibc's largest heap block (DINOv2's attention maps and MLP activations, the
  // DD-PPO stem's 24 x 32 x 128 x 128 floats), so they were mmapped and page-faulted at every
  // layer: on an AVX2 EPYC, two workers' SmartWay steps faulted 106k pages and cost 4.44 CPU-s
  // with whole batches, 52k and 3.87 s with the RGB encoder per panorama (bench_nav). The depth
  // encoder per panorama too: 2.86 against 3.16 CPU-s a step, in runs minutes apart.
  const int64_t chunk = v;
  ViewFeatures f;
  f.depth = inViewChunks(in.depth, chunk, [&](const torch::Tensor& views) {
    return depth_->forward(views.unsqueeze(1).to(dtypeOf(config_.precision.depth)))
        .to(torch::kFloat);
  });
  if (rgb_) {
    f.rgb = inViewChunks(in.rgb, chunk, [&](torch::Tensor views) {
      if (config_.rgb_preprocess == RgbPreprocess::kHfDinov2) views = hfDinov2Resize(views);
      const auto x = ResNet50Impl::preprocess(views).to(dtypeOf(config_.precision.rgb));
      return (resnet_ ? resnet_->forward(x) : dino_->forward(x)).to(torch::kFloat);
    });
  }
  return f;
}

void WaypointModel::checkImageSizes(int views, int rgb_w, int rgb_h, int depth_w,
                                    int depth_h) const {
  const auto o = predictor_->options;
  auto sizes = [&] {
    return std::to_string(views) + " views, RGB " + std::to_string(rgb_w) + "x" +
           std::to_string(rgb_h) + ", depth " + std::to_string(depth_w) + "x" +
           std::to_string(depth_h);
  };
  if (views != o.num_views())
    throw core::InputError("the images have " + sizes() + "; the predictor takes " +
                           std::to_string(o.num_views()) + " views");
  torch::NoGradGuard no_grad;
  const auto depth_feature =
      depth_->forward(torch::zeros({1, 1, depth_h, depth_w}, dtypeOf(config_.precision.depth)));
  if (depth_feature[0].numel() != o.depth_feature_dim())
    throw core::InputError("the images have " + sizes() + ": the DD-PPO depth encoder turns a " +
                           std::to_string(depth_w) + "x" + std::to_string(depth_h) + " view into " +
                           std::to_string(depth_feature[0].numel()) +
                           " values, the predictor takes " + std::to_string(o.depth_feature_dim()) +
                           " (128 x 4 x 4, from 256x256 depth); render the depth at 256x256 or set "
                           "model.input_adapter: resize");
  if (!rgb_) return;
  auto view = torch::zeros({1, rgb_h, rgb_w, 3}, torch::kUInt8);
  if (config_.rgb_preprocess == RgbPreprocess::kHfDinov2) view = hfDinov2Resize(view);
  const auto x = ResNet50Impl::preprocess(view).to(dtypeOf(config_.precision.rgb));
  torch::Tensor rgb_feature;
  try {
    rgb_feature = resnet_ ? resnet_->forward(x) : dino_->forward(x);
  } catch (const c10::Error&) {  // e.g. fewer pixels than DINOv2's 14-pixel patches need
    throw core::InputError(
        "the images have " + sizes() + ": the " + std::string(rgbEncoderName(config_.rgb_encoder)) +
        " encoder cannot take a " + std::to_string(rgb_w) + "x" + std::to_string(rgb_h) +
        " view (it takes 224x224 RGB; model.input_adapter: resize brings views there)");
  }
  if (rgb_feature[0].numel() != o.rgb_feature_dim())
    throw core::InputError(
        "the images have " + sizes() + ": the " + std::string(rgbEncoderName(config_.rgb_encoder)) +
        " encoder turns a " + std::to_string(rgb_w) + "x" + std::to_string(rgb_h) + " view into " +
        std::to_string(rgb_feature[0].numel()) + " values, the predictor takes " +
        std::to_string(o.rgb_feature_dim()) + " (from 224x224 RGB)");
}

torch::Tensor predictLogits(WaypointPredictor& predictor, const ViewFeatures& f, Precision head) {
  const Bf16Autocast autocast(head == Precision::kBf16);
  const auto dtype = predictor->parameters().front().scalar_type();
  const auto rgb = f.rgb.defined() ? f.rgb.to(dtype) : f.rgb;
  return predictor->forward(rgb, f.depth.to(dtype)).to(torch::kFloat);
}

torch::Tensor WaypointModel::predict(const ViewFeatures& f) const {
  return predictLogits(predictor_, f, config_.precision.head);
}

std::vector<Waypoint> WaypointModel::waypoints(const torch::Tensor& logits) const {
  return extractWaypoints(logits, config_.nms);
}

PanoramaTensors panoramaTensors(const std::vector<core::ImageU8>& rgb,
                                const std::vector<core::ImageF32>& depth) {
  if (depth.empty()) throw core::InputError("panorama has no depth views");
  if (!rgb.empty() && rgb.size() != depth.size())
    throw core::InputError("panorama has " + std::to_string(rgb.size()) + " RGB and " +
                           std::to_string(depth.size()) + " depth views");
  auto same = [](const auto& views, const char* what) {
    for (const auto& im : views)
      if (im.width != views[0].width || im.height != views[0].height ||
          im.channels != views[0].channels)
        throw core::InputError(std::string("panorama ") + what + " views differ in size");
  };
  same(depth, "depth");
  PanoramaTensors out;
  std::vector<torch::Tensor> d;
  for (const auto& im : depth) {
    if (im.channels != 1) throw core::InputError("depth views must have one channel");
    d.push_back(
        torch::from_blob(const_cast<float*>(im.data.data()), {im.height, im.width}, torch::kFloat));
  }
  out.depth = torch::stack(d).unsqueeze(0);  // stack copies
  if (!rgb.empty()) {
    same(rgb, "RGB");
    std::vector<torch::Tensor> r;
    for (const auto& im : rgb) {
      if (im.channels != 3) throw core::InputError("RGB views must have three channels");
      r.push_back(torch::from_blob(const_cast<uint8_t*>(im.data.data()), {im.height, im.width, 3},
                                   torch::kUInt8));
    }
    out.rgb = torch::stack(r).unsqueeze(0);
  }
  return out;
}

PanoramaTensors resizeToEncoderInput(const torch::Tensor& rgb_u8, const torch::Tensor& depth,
                                     const EncoderInputSize& size, bool resize_rgb) {
  namespace F = torch::nn::functional;
  PanoramaTensors out{rgb_u8, depth};
  if (depth.size(1) != size.depth_height || depth.size(2) != size.depth_width)
    out.depth = F::interpolate(depth.unsqueeze(1),
                               F::InterpolateFuncOptions()
                                   .size(std::vector<int64_t>{size.depth_height, size.depth_width})
                                   .mode(torch::kNearest))
                    .squeeze(1);
  if (resize_rgb && rgb_u8.defined() &&
      (rgb_u8.size(1) != size.rgb_height || rgb_u8.size(2) != size.rgb_width)) {
    const auto x = rgb_u8.permute({0, 3, 1, 2}).to(torch::kFloat);
    out.rgb = F::interpolate(x, F::InterpolateFuncOptions()
                                    .size(std::vector<int64_t>{size.rgb_height, size.rgb_width})
                                    .mode(torch::kBilinear)
                                    .align_corners(false))
                  .round()
                  .clamp(0, 255)
                  .to(torch::kUInt8)
                  .permute({0, 2, 3, 1})
                  .contiguous();
  }
  return out;
}

bool WaypointModel::resizesInput(const core::CameraRigConfig& rig) const {
  if (config_.input_adapter != InputAdapter::kResize) return false;
  const auto in = inputSize();
  const bool depth = rig.depth.width != in.depth_width || rig.depth.height != in.depth_height;
  const bool rgb = rgb_ && config_.rgb_preprocess == RgbPreprocess::kDirect &&
                   (rig.rgb.width != in.rgb_width || rig.rgb.height != in.rgb_height);
  return depth || rgb;
}

void WaypointModel::checkInput(const core::CameraRigConfig& rig) const {
  if (!resizesInput(rig)) {
    checkImageSizes(rig.num_views, rig.rgb.width, rig.rgb.height, rig.depth.width,
                    rig.depth.height);
    return;
  }
  const auto in = inputSize();
  const bool rgb_resized = rgb_ && config_.rgb_preprocess == RgbPreprocess::kDirect;
  checkImageSizes(rig.num_views, rgb_resized ? in.rgb_width : rig.rgb.width,
                  rgb_resized ? in.rgb_height : rig.rgb.height, in.depth_width, in.depth_height);
}

}  // namespace smartway::model
