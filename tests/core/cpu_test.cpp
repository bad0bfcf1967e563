#include "core/cpu.h"

#include <gtest/gtest.h>

#include <string>

#include "testing/support.h"

namespace smartway::core {
namespace {
using smartway::testing::runCommand;

CpuInfo withAvx512(bool avx512f) {
  CpuInfo cpu;
  cpu.avx2 = cpu.fma = true;
  cpu.avx512f = avx512f;
  return cpu;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Cpu, BlasCoreWarningOnlyWhereAvx512IsLost) {
  const std::string forced = blasCoreWarning(withAvx512(true), "Haswell", "Haswell");
  EXPECT_TRUE(has(forced, "OPENBLAS_CORETYPE=Haswell is set")) << forced;
  const std::string unknown_cpu = blasCoreWarning(withAvx512(true), "Zen", "");
  EXPECT_TRUE(has(unknown_cpu, "OPENBLAS_CORETYPE=SkylakeX")) << unknown_cpu;
  for (const char* avx512_core : {"SkylakeX", "Cooperlake", "sapphirerapids"})
    EXPECT_EQ(blasCoreWarning(withAvx512(true), avx512_core, avx512_core), "") << avx512_core;
  EXPECT_EQ(blasCoreWarning(withAvx512(false), "Haswell", "Haswell"), "");  // nothing to lose
  EXPECT_EQ(blasCoreWarning(withAvx512(true), "", ""), "");                 // no OpenBLAS
}

// OpenBLAS reads OPENBLAS_CORETYPE when it loads, so the forced core is seen from a process
// started with it: smartway_info, which prints what blasInfo() returns.
TEST(Cpu, SmartwayInfoReportsTheOpenBlasCoreAndWhoForcedIt) {
  const std::string info = (smartway::testing::binDir() / "smartway_info").string();
  const auto forced = runCommand("OPENBLAS_CORETYPE=Haswell " + info);
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  if (has(forced.output, "blas         not OpenBLAS")) GTEST_SKIP() << "no OpenBLAS loaded";
  EXPECT_TRUE(has(forced.output, "core Haswell, forced by OPENBLAS_CORETYPE=Haswell"))
      << forced.output;
  // The warning is this CPU's: only where it has AVX-512 do Haswell's kernels lose anything.
  EXPECT_EQ(has(forced.output, "without AVX-512, because OPENBLAS_CORETYPE=Haswell is set"),
            cpuInfo().avx512f)
      << forced.output;
  const auto detected = runCommand("env -u OPENBLAS_CORETYPE " + info);
  ASSERT_EQ(detected.exit_code, 0) << detected.output;
  EXPECT_TRUE(has(detected.output, ", core ")) << detected.output;
  EXPECT_FALSE(has(detected.output, "forced by")) << detected.output;
}

}  // namespace
}  // namespace smartway::core
