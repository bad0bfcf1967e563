#include "model/int8_linear.h"

#include <ATen/Context.h>
#include <ATen/core/dispatch/Dispatcher.h>
#include <ATen/native/quantized/PackedParams.h>
#include <torch/torch.h>

#include <algorithm>
#include <mutex>
#include <stdexcept>

namespace smartway::model {

struct Int8Linear::Packed {
  c10::intrusive_ptr<LinearPackedParamsBase> params;
};

namespace {
// Picks the engine once, for the process (the quantized ops read it from the global context).
at::QEngine selectEngine() {
  static const at::QEngine engine = [] {
    const auto& supported = at::globalContext().supportedQEngines();
    for (const auto e : {at::QEngine::ONEDNN, at::QEngine::QNNPACK})
      if (std::find(supported.begin(), supported.end(), e) != supported.end()) {
        at::globalContext().setQEngine(e);
        return e;
      }
    throw std::runtime_error(
        "this LibTorch has no quantized engine for int8 (neither oneDNN nor QNNPACK)");
  }();
  return engine;
}
}  // namespace

const char* Int8Linear::engine() {
  return selectEngine() == at::QEngine::ONEDNN ? "onednn" : "qnnpack";
}

Int8Linear::Int8Linear(const torch::nn::Linear& linear) {
  selectEngine();
  torch::NoGradGuard no_grad;
  const auto w = linear->weight.detach().to(torch::kFloat).contiguous();
  out_features_ = w.size(0);
  // Symmetric per output channel: scale = max |w| / 127.5, zero point 0 (PyTorch's qint8 rule).
  const auto scales = (w.abs().amax(1).clamp_min(1e-8) / 127.5).to(torch::kDouble);
  const auto zero_points = torch::zeros({out_features_}, torch::kLong);
  const auto qweight = at::quantize_per_channel(w, scales, zero_points, 0, torch::kQInt8);
  c10::optional<at::Tensor> bias;
  if (linear->bias.defined()) bias = linear->bias.detach().to(torch::kFloat).contiguous();
  static const auto prepack = c10::Dispatcher::singleton()
                                  .findSchemaOrThrow("quantized::linear_prepack", "")
                                  .typed<c10::intrusive_ptr<LinearPackedParamsBase>(
                                      at::Tensor, c10::optional<at::Tensor>)>();
  packed_ = std::make_shared<const Packed>(Packed{prepack.call(qweight, bias)});
}

torch::Tensor Int8Linear::operator()(const torch::Tensor& x) const {
  TORCH_CHECK(x.dim() >= 1, "Int8Linear: input must have a feature dimension");
  auto sizes = x.sizes().vec();
  const auto flat = x.to(torch::kFloat).reshape({-1, sizes.back()}).contiguous();
  sizes.back() = out_features_;
  return packed_->params->apply_dynamic(flat, /*reduce_range=*/true).reshape(sizes);
}

}  // namespace smartway::model
