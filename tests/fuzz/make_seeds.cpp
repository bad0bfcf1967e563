// Writes the binary seed files of the fuzz corpora (tests/fuzz/corpus/{waypoint_reader,checkpoint})
// with the real writers, small enough for libFuzzer's -max_len:
//   cmake --build build --target make_fuzz_seeds && build/bin/make_fuzz_seeds tests/fuzz/corpus
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>

#include "core/atomic_file.h"
#include "data/waypoint_store.h"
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
  data::WaypointWriter writer(corpus / "waypoint_reader/two_samples.h5", rig, "{\"mode\": \"smartway\"}");
  for (int i = 0; i < 2; ++i) {
    data::WaypointSample s;
    s.scene_id = "scene";
    s.viewpoint_id = "vp" + std::to_string(i);
    s.position = {float(i), 0.f, 1.f};
    s.rgb.assign(2, core::ImageU8(2, 2, 3));
    s.depth.assign(2, core::ImageF32(2, 2, 1));
    s.target[5] = 1.f;
    s.neighbours = {{1.f, 0.f, 0.f}};
    writer.append(s);
  }
  writer.commit();
  torch::manual_seed(0);
  const std::map<std::string, torch::Tensor> weights{{"fc.weight", torch::randn({2, 3})}, {"fc.bias", torch::zeros({2})}};
  // checkpoint_fuzz reads the first byte as the parser's pick (odd: checkpoint) and the rest as the file.
  const auto prefixed = [&](const fs::path& file, char pick) {
    core::writeFileAtomic(corpus / "checkpoint" / file.filename(), std::string(1, pick) + core::readFile(file));
    fs::remove(file);
  };
  model::writeTensorDict(corpus / "tensor_dict.pt", weights);
  prefixed(corpus / "tensor_dict.pt", 0);
  model::Checkpoint c{"rgb_encoder: none\nfusion: depth_only\n", 3, weights, std::string(16, '\x01'), "hash",
                      "{\"epoch\": 3}", 0.5, 7, rig.toJson()};
  model::saveCheckpoint(corpus / "checkpoint.pt", c);
  prefixed(corpus / "checkpoint.pt", 1);
  std::printf("wrote the seeds under %s\n", corpus.c_str());
  return 0;
}
