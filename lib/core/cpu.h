#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// What the CPU can do, from cpuid (and xgetbv: whether the OS saves the AVX-512 and AMX state),
// not from its model name: the vector ISAs LibTorch's kernels pick from, and whether bfloat16
// is native (AVX512_BF16 or AMX-BF16) or emulated by oneDNN, 30-70x slower than fp32 (measured
// on an AVX2-only AMD EPYC: README "Precision").
// SMARTWAY_CPU_BF16=0|1 overrides the bf16 answer (tests pin it so results do not depend on the
// host; a VM whose cpuid lies can too); `source` says which answered.
#include <string>

namespace smartway::core {

struct CpuInfo {
  std::string vendor, brand;
  bool avx2 = false, fma = false, avx512f = false, avx512_bf16 = false, amx_bf16 = false;
  bool native_bf16 = false;  ///< avx512_bf16 or amx_bf16, with the OS saving their registers
  std::string bf16_source;   ///< "cpuid" or "SMARTWAY_CPU_BF16"
  /// "AVX2 FMA AVX-512F AVX512_BF16 AMX-BF16" (what is there, in that order), or "baseline x86-64".
  std::string isa() const;
};

/// Reads cpuid now (cheap; the override is read each call).
CpuInfo cpuInfo();

}  // namespace smartway::core
