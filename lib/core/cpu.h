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

/// The BLAS in this process where it is OpenBLAS (Debian's LibTorch runs its fp32 GEMMs on it:
/// the Linear layers, DINOv2's attention): which kernel set ("core") it runs, and whether the
/// environment forced it. OpenBLAS reads OPENBLAS_CORETYPE once, when it loads, so a process can
/// only report it. A core without AVX-512 on a CPU with it costs the fp32 GEMMs up to 2x: SmartWay
/// fp32 took 0.87 against 0.53 s a panorama at two threads on a Zen 5 EPYC whose environment set
/// OPENBLAS_CORETYPE=Haswell (README "Benchmarks").
struct BlasInfo {
  std::string library;      ///< openblas_get_config() ("OpenBLAS 0.3.21 DYNAMIC_ARCH ..."), ""
                            ///< where no OpenBLAS is loaded
  std::string core;         ///< openblas_get_corename(): "Haswell", "SkylakeX", "Cooperlake", ...
  std::string forced_core;  ///< OPENBLAS_CORETYPE as set, "" when unset
  std::string warning;      ///< blasCoreWarning() for this CPU and core; "" when nothing is lost
  /// "OpenBLAS 0.3.21 ..., core Cooperlake" (", forced by OPENBLAS_CORETYPE=..." where it is), or
  /// "not OpenBLAS".
  std::string describe() const;
};

/// Looks the OpenBLAS entry points up in the process (no link dependency) and applies the rule.
BlasInfo blasInfo();

/// What a benchmark row ran on: "AVX2 FMA AVX-512F AVX512_BF16, OpenBLAS core Cooperlake".
std::string kernelsLabel();

/// Why fp32 GEMMs run below `cpu`'s ISA with OpenBLAS `core`, and what to do, or "" where they do
/// not: a CPU with AVX-512F and a core other than OpenBLAS's AVX-512 ones (SkylakeX, Cooperlake,
/// SapphireRapids), as forced by `forced_core` (OPENBLAS_CORETYPE) or picked by an OpenBLAS that
/// does not know the CPU.
std::string blasCoreWarning(const CpuInfo& cpu, const std::string& core,
                            const std::string& forced_core);

}  // namespace smartway::core
