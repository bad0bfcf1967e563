#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// A Linear layer's int8 twin, by LibTorch's own quantized kernels (oneDNN; this Debian LibTorch
// has no FBGEMM): the weights are quantized once, per output channel and symmetric, and packed by
// `quantized::linear_prepack`; each call quantizes its input from the input's own range and runs
// `linear_dynamic`, fp32 in and out. That is torch.ao.quantization.quantize_dynamic's rule with
// per_channel_dynamic_qconfig (activations with reduce_range, 7 bits, as Python's dynamic Linear
// passes it: safe on AVX2's u8 x s8 pair sums). `precision.rgb: int8` applies it to DINOv2's
// blocks (model/waypoint_model.h).
#include <torch/nn/modules/linear.h>

#include <memory>

namespace smartway::model {

class Int8Linear {
 public:
  /// Quantizes and packs `linear`'s current weights (later changes to them are not seen).
  explicit Int8Linear(const torch::nn::Linear& linear);
  /// x [..., in] float -> [..., out] float.
  torch::Tensor operator()(const torch::Tensor& x) const;

  /// The quantized engine that runs it ("onednn", or "qnnpack" where oneDNN is absent); throws
  /// std::runtime_error where this LibTorch has neither.
  static const char* engine();

 private:
  struct Packed;
  std::shared_ptr<const Packed> packed_;
  int64_t out_features_ = 0;
};

}  // namespace smartway::model
