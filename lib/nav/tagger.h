#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// Object tags for a candidate (the words a navigator matches to the instruction), behind one
// interface, so the simulator's ground truth and a robot's tagging model are interchangeable:
//   semantic     the categories a camera facing the candidate sees in the simulator's semantic
//                render, largest area first, structure (floor, walls, ceiling) left out
//   none         no tags
//   torchscript  a user-supplied multi-label tagging model (e.g. RAM, exported with
//                torch.jit.trace / script) applied to the candidate's RGB image: input
//                [1, 3, input_px, input_px] float RGB normalised with ImageNet's mean and std,
//                output [1, L] logits (or a tuple whose first element is), `labels` a text file
//                with the L label names one per line; tags are the labels whose sigmoid reaches
//                `threshold` (or its line of `thresholds`), highest first, at most `max_tags`.
//                RAM++ as SmartWay uses it (SmartWay-Code 97af4df base_il_trainer.py:424-442:
//                each candidate's view resized to 384 x 384, ImageNet-normalised, one
//                inference_ram call each; recognize-anything ram_plus.py generate_tag):
//                `order: label_list` (tag-list order, sigmoid strictly above the class threshold),
//                `thresholds` its per-class file, `delete` its deleted tags, `max_tags: 0` (no
//                cap); scripts/export_ram.py writes all four files from a RAM++ checkpoint
//
// Thread safety: tags() may be called from several threads (the TorchScript tagger serialises
// its forward passes).
#include <memory>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/camera_rig.h"
#include "core/image.h"
#include "sim/renderer.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::nav {

struct SceneAssets;

/// Where a candidate's object tags come from (`tagger.type`).
enum class TaggerType {
  kSemantic,     ///< the simulator's semantic render (ground truth)
  kNone,         ///< no tags
  kTorchscript,  ///< a tagging model exported to TorchScript (RAM++)
};
inline constexpr core::EnumName<TaggerType> kTaggerTypeNames[] = {
    {TaggerType::kSemantic, "semantic"},
    {TaggerType::kNone, "none"},
    {TaggerType::kTorchscript, "torchscript"},
};
/// The order a torchscript tagger lists its labels in (`tagger.order`).
enum class TagOrder {
  kScore,      ///< highest score first, a label kept at score >= threshold (ours)
  kLabelList,  ///< the label list's order and RAM++'s `>` rule
};
inline constexpr core::EnumName<TagOrder> kTagOrderNames[] = {
    {TagOrder::kScore, "score"},
    {TagOrder::kLabelList, "label_list"},
};

struct TaggerConfig {
  TaggerType type = TaggerType::kSemantic;
  int max_tags = 5;           ///< tags kept per candidate, [0, 50]; 0: all
  int image_px = 96;          ///< semantic: side of the render, [16, 1024]
  std::string model, labels;  ///< torchscript: the .pt file and its label list
  int input_px = 384;         ///< torchscript: the model's input side (RAM: 384), [16, 2048]
  double threshold = 0.5;     ///< torchscript: sigmoid score to keep a label, [0, 1]
  std::string
      thresholds;  ///< torchscript: per-label thresholds, one per line in label order ("" = none)
  std::string
      delete_list;  ///< torchscript `delete`: label names never output, one per line ("" = none)
  TagOrder order = TagOrder::kScore;  ///< torchscript `order`

  /// Reads a `tagger` section. ConfigError for torchscript without model or labels.
  static TaggerConfig fromConfig(const core::ConfigSection& section);
};

/// What a tagger may look at for one candidate.
struct TagView {
  const SceneAssets* scene = nullptr;    ///< null on a robot
  sim::CameraPose pose;                  ///< the camera facing the candidate (simulator)
  double hfov_deg = 90;                  ///< the rig's RGB field of view
  const core::ImageU8* image = nullptr;  ///< RGB facing the candidate, when rendered or captured
};

class Tagger {
 public:
  virtual ~Tagger() = default;
  virtual std::string name() const = 0;
  /// Whether tags() needs TagView::image (the runner renders it then).
  virtual bool needsImage() const { return false; }
  /// Tags, most salient first. InputError when the view lacks what the tagger needs.
  virtual std::vector<std::string> tags(const TagView& view) const = 0;
};

/// InputError for a model or label file that is missing, unloadable or of another size.
std::unique_ptr<Tagger> makeTagger(const TaggerConfig& config);

}  // namespace smartway::nav
