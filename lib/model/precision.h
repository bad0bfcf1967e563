#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// The model's numeric precision, free of LibTorch: evaluation configs (eval_vln, eval_waypoint,
// navigate_step) carry one to replace a checkpoint's (model/checkpoint.h).
#include <string>

#include "core/enum_names.h"

namespace smartway::core {
class ConfigSection;
struct CpuInfo;
}  // namespace smartway::core

namespace smartway::model {

/// Numeric precision of one part of the model.
///   rgb, depth  the frozen encoder's weights and compute in that dtype (features are returned
///               as float either way). GroupNorm in bf16 is slower and 11 % off on this CPU, so
///               depth stays fp32 unless asked.
///   head        bf16 means one thing everywhere: CPU autocast to bfloat16 (linear and matmul in
///               bf16, LayerNorm in fp32) over fp32 weights, in training, validation,
///               eval_waypoint, eval_vln and the TorchScript export. Checkpoints hold fp32.
/// `auto` (the default of every part) resolves when the config is read (core/cpu.h):
///   rgb    bf16 where the CPU has native bf16 (AVX512_BF16 or AMX-BF16), else fp32
///   depth  fp32 (ours: GroupNorm in bf16 is slower and 11 % off even with native bf16)
///   head   fp32 (ours: training and the 1e-6 parity with Python stay fp32; bf16 is asked for)
/// An explicit bf16 on a CPU without native bf16 is a ConfigError naming the measured cost,
/// unless `precision.allow_emulated: true`. Native means oneDNN may use it too (core/cpu.h:
/// ONEDNN_MAX_CPU_ISA can cap it), and where that cap is below avx512_core on a CPU with
/// AVX-512, bf16 cannot run at all: a ConfigError whatever allow_emulated says.
///   rgb: int8  (asked for only; auto never picks it) DINOv2's block Linear layers by LibTorch's
///              dynamic int8 quantization (model/int8_linear.h); a ConfigError for ResNet-50.
///              Its speed and its effect on the waypoint metrics: README "Performance".
enum class Precision { kFp32, kBf16, kInt8 };
inline constexpr core::EnumName<Precision> kPrecisionNames[] = {
    {Precision::kFp32, "fp32"},
    {Precision::kBf16, "bf16"},
    {Precision::kInt8, "int8"},
};
inline const char* precisionName(Precision precision) {
  return core::enumName(kPrecisionNames, precision);
}

struct PrecisionConfig {
  Precision rgb = Precision::kFp32;
  Precision depth = Precision::kFp32;
  Precision head = Precision::kFp32;
  bool allow_emulated = false;  ///< `precision.allow_emulated`: take bf16 on a CPU that emulates it
  std::string reason;           ///< what was chosen and why, for the log and metrics.json

  /// Reads `precision: {rgb, depth, head, allow_emulated}` of `parent` (absent keys: auto) and
  /// resolves auto on this CPU. The keys of older versions are ConfigErrors naming the new ones.
  static PrecisionConfig fromConfig(const core::ConfigSection& parent);
  /// The same on `cpu` (tests give it a CPU that this host is not).
  static PrecisionConfig fromConfig(const core::ConfigSection& parent, const core::CpuInfo& cpu);
};

}  // namespace smartway::model
