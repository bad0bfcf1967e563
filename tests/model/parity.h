#pragma once
// Runs tests/model/make_parity.py once per component and process; returns the folder with
// <component>_weights.pt and <component>_io.pt.
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>

#include "model/weights.h"
#include "testing/support.h"

namespace smartway::model::parity {

inline std::filesystem::path files(const std::string& component) {
  static std::map<std::string, std::filesystem::path> made;
  static smartway::testing::TempDir* dir = nullptr;
  if (!dir) dir = new smartway::testing::TempDir();  // lives for the process: shared by the tests
  auto it = made.find(component);
  if (it != made.end()) return it->second;
  const auto r =
      smartway::testing::runCommand(smartway::testing::python() + " tests/model/make_parity.py " +
                                    component + " " + dir->path().string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  made[component] = dir->path();
  return dir->path();
}

inline std::map<std::string, torch::Tensor> io(const std::string& component) {
  return readTensorDict(files(component) / (component + "_io.pt"));
}

/// `component`'s parity weights into `module` (a module holder), in eval mode.
template <typename Holder>
void loadWeights(Holder& module, const std::string& component) {
  loadStateDict(*module, files(component) / (component + "_weights.pt"));
  module->eval();
}

/// Largest absolute difference.
inline double maxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  return (a.to(torch::kDouble) - b.to(torch::kDouble)).abs().max().item<double>();
}

}  // namespace smartway::model::parity
