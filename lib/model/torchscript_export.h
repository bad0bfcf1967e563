#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// TorchScript export of a waypoint model by tracing (LibTorch cannot script C++ modules):
// the parameters become attributes of a new torch::jit::Module and the traced graph its
// forward, so Python's torch.jit.load and C++'s torch::jit::load both run it.
//   features: forward(rgb_feats [B*12, ...], depth_feats [B*12, 128, 4, 4]) -> logits [B, 120, 12]
//   with encoders: forward(rgb uint8 [B, 12, H, W, 3], depth [B, 12, h, w]) -> logits, at the
//   camera's view sizes `views` (the checkpoint's training rig): the model's input_adapter runs
//   inside the traced graph, so the file takes the camera's images as they come.
// The trace fixes the batch size and image sizes of the example inputs.
#include <filesystem>

#include "model/waypoint_model.h"

namespace smartway::model {

/// Writes the TorchScript file atomically; returns the example output it traced.
torch::Tensor exportTorchScript(WaypointModel& model, bool with_encoders,
                                const std::filesystem::path& path, int64_t batch = 1,
                                const EncoderInputSize& views = {});

}  // namespace smartway::model
