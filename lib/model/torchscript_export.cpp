#include "model/torchscript_export.h"

#include <torch/csrc/jit/api/module.h>
#include <torch/csrc/jit/frontend/tracer.h>
#include <torch/torch.h>

#include "core/atomic_file.h"

namespace smartway::model {
namespace fs = std::filesystem;

namespace {
void adopt(torch::jit::Module& target, const torch::nn::Module& source, const std::string& prefix) {
  for (const auto& p : source.named_parameters()) {
    std::string name = prefix + p.key();
    std::replace(name.begin(), name.end(), '.', '_');
    target.register_parameter(name, p.value(), false);
  }
  for (const auto& b : source.named_buffers()) {
    std::string name = prefix + b.key();
    std::replace(name.begin(), name.end(), '.', '_');
    target.register_buffer(name, b.value());
  }
}
}  // namespace

torch::Tensor exportTorchScript(WaypointModel& model, bool with_encoders, const fs::path& path,
                                int64_t batch, const EncoderInputSize& views) {
  torch::NoGradGuard no_grad;
  auto& predictor = model.predictor();
  predictor->eval();
  const auto& o = predictor->options;
  torch::jit::Module m(with_encoders ? "SmartWayWaypointModel" : "SmartWayWaypointPredictor");
  adopt(m, *predictor, "predictor_");
  std::vector<torch::Tensor> example;
  std::function<torch::Tensor(const std::vector<torch::Tensor>&)> fn;
  if (with_encoders) {
    if (model.rgbEncoder()) adopt(m, *model.rgbEncoder(), "rgb_");
    adopt(m, *model.depthEncoder(), "depth_");
    example = {torch::randint(0, 255, {batch, o.num_views(), views.rgb_height, views.rgb_width, 3},
                              torch::kUInt8),
               torch::rand({batch, o.num_views(), views.depth_height, views.depth_width})};
    fn = [&](const std::vector<torch::Tensor>& in) {
      return model.predict(model.encode(in[0], in[1]));
    };
  } else {
    const int64_t n = batch * o.num_views();
    example = {o.fusion() == Fusion::kCwp ? torch::randn({n, 2048, 7, 7})
                                          : torch::randn({n, o.rgb_feature_dim()}),
               torch::randn({n, 128, 4, 4})};
    // Through predict(): float features in and float logits out also for a bf16 head.
    fn = [&](const std::vector<torch::Tensor>& in) {
      return model.predict(ViewFeatures{in[0], in[1]});
    };
  }
  torch::jit::Stack inputs(example.begin(), example.end());
  auto traced = torch::jit::tracer::trace(
      inputs,
      [&](torch::jit::Stack in) -> torch::jit::Stack {
        std::vector<torch::Tensor> t;
        for (auto& v : in) t.push_back(v.toTensor());
        return {fn(t)};
      },
      [](const torch::autograd::Variable&) { return std::string(); }, /*strict=*/true,
      /*force_outplace=*/false, &m);
  auto graph = traced.first->graph;
  auto method = m._ivalue()->compilation_unit()->create_function(
      c10::QualifiedName(*m.type()->name(), "forward"), graph);
  m.type()->addMethod(method);
  core::writeAtomic(path, [&](const fs::path& tmp) { m.save(tmp.string()); });
  return traced.second.at(0).toTensor();
}

}  // namespace smartway::model
