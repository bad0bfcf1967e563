// Writes the binary seed files of the fuzz corpora (tests/fuzz/corpus/checkpoint; waypoint_reader_fuzz writes its own template file)
// with the real writers, small enough for libFuzzer's -max_len:
//   cmake --build build --target make_fuzz_seeds && build/bin/make_fuzz_seeds tests/fuzz/corpus
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/camera_rig.h"
#include "model/checkpoint.h"
#include "model/weights.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace smartway;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path corpus = argv[1];
  core::CameraRigConfig rig;
  rig.num_views = 2;
  rig.rgb = {2, 2, 90};
  rig.depth.width = rig.depth.height = 2;
  torch::manual_seed(0);
  const std::map<std::string, torch::Tensor> weights{{"fc.weight", torch::randn({2, 3})},
                                                     {"fc.bias", torch::zeros({2})}};
  // checkpoint_fuzz reads the first byte as the parser's pick (odd: checkpoint) and the rest as the file.
  const auto prefixed = [&](const fs::path& file, char pick) {
    core::writeFileAtomic(corpus / "checkpoint" / file.filename(),
                          std::string(1, pick) + core::readFile(file));
    fs::remove(file);
  };
  model::writeTensorDict(corpus / "tensor_dict.pt", weights);
  prefixed(corpus / "tensor_dict.pt", 0);
  const std::map<std::string, torch::Tensor> adamw{{"fc.bias/step", torch::tensor(int64_t{3})},
                                                   {"fc.bias/exp_avg", torch::ones({2})},
                                                   {"fc.bias/exp_avg_sq", torch::full({2}, 0.5)}};
  model::Checkpoint c{"rgb_encoder: none\nfusion: depth_only\n",
                      3,
                      weights,
                      adamw,
                      "hash",
                      "{\"epoch\": 3}",
                      0.5,
                      7,
                      rig.toJson()};
  model::saveCheckpoint(corpus / "checkpoint.pt", c);
  prefixed(corpus / "checkpoint.pt", 1);
  std::printf("wrote the seeds under %s\n", corpus.c_str());
  return 0;
}
