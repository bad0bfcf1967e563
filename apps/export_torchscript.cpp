// export_torchscript: writes a trained predictor as TorchScript that Python's torch.jit.load
// and C++'s torch::jit::load run.
//   export_torchscript --checkpoint runs/x/checkpoints/best.pt --out model.pt [--with-encoders]
// forward(rgb_feats, depth_feats) -> logits [B, 120, 12]; with --with-encoders
// forward(rgb uint8 [B, 12, H, W, 3], depth [B, 12, h, w]) -> logits at the sizes of the camera
// the checkpoint was trained on; its model.input_adapter runs inside (model::adaptRig).
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/run.h"
#include "model/torchscript_export.h"
#include "model/checkpoint.h"

using namespace smartway;

int main(int argc, char** argv) {
  std::string checkpoint, output;
  bool with_encoders = false;
  int64_t batch = 1;
  return core::runApp(
      "export_torchscript", "Export a trained waypoint predictor to TorchScript", argc, argv,
      [&](core::AppFlags& flags) {
        flags.option("--checkpoint", checkpoint, "train_waypoint checkpoint").required();
        flags.flag("--with-encoders", with_encoders,
                   "Include the frozen encoders: forward(rgb, depth)");
        flags.option("--batch", batch, "Batch size the trace fixes (panoramas)").range(1, 1024);
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("export_torchscript needs --out FILE");
        run.finishConfig();
        output = run.outDir().string();
        const auto c = model::loadCheckpoint(checkpoint, model::OptimizerState::kSkip);
        auto model = model::modelFromCheckpoint(c);
        model::EncoderInputSize views = model->inputSize();
        if (const auto rigs = model::trainingRigs(c);
            !rigs.empty()) {  // the (first) training camera's sizes
          const auto& rig = rigs.front();
          const auto adapted = model::adaptRig(*model, c, rig);
          views = {rig.rgb.width, rig.rgb.height, rig.depth.width, rig.depth.height};
          if (with_encoders && adapted.resize)
            spdlog::info("export_torchscript: {}", adapted.describe(rig));
        }
        model::exportTorchScript(*model, with_encoders, output, batch, views);
        spdlog::info("wrote {} ({})", output,
                     with_encoders
                         ? fmt::format("forward(rgb [B, 12, {}, {}, 3], depth [B, 12, {}, {}])",
                                       views.rgb_height, views.rgb_width, views.depth_height,
                                       views.depth_width)
                         : "forward(rgb_feats, depth_feats)");
        return 0;
      },
      /*out_is_file=*/true);
}
