#include "nav/tagger.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "nav/fixture.h"
#include "nav/scene_assets.h"
#include "sim/scene.h"
#include "testing/support.h"

namespace smartway::nav {
namespace {

TEST(Tagger, SemanticTagsAreObjectsLargestFirstWithoutStructure) {
  const auto& e = fixture::world().episodes.front();
  SceneCacheOptions so;
  so.scenes_dir = fixture::world().scenes();
  const auto scene = loadSceneAssets(e.scene_id, so);
  TaggerConfig c;
  c.max_tags = 3;
  const auto tagger = makeTagger(c);
  int tagged = 0;
  for (int k = 0; k < 12; ++k) {
    const sim::CameraPose pose{e.start_position + core::Vec3{0, 1.25f, 0}, k * core::kPi / 6};
    const auto tags = tagger->tags({scene.get(), pose, 90, nullptr});
    EXPECT_LE(tags.size(), 3u);
    for (const auto& t : tags) EXPECT_FALSE(sim::isStructureCategory(t)) << t;
    tagged += !tags.empty();
  }
  EXPECT_GT(tagged, 0) << "no view of the house shows an object";
  EXPECT_THROW(tagger->tags({nullptr, {}, 90, nullptr}),
               core::InputError);  // a robot has no semantic render
  EXPECT_TRUE(makeTagger([] {
                TaggerConfig n;
                n.type = TaggerType::kNone;
                return n;
              }())
                  ->tags({scene.get(), {}, 90, nullptr})
                  .empty());
}

// A tagging model exported from Python: scores "red thing" by how red the image is, "green
// thing" by how green, "never" always low.
void exportTaggingModel(const std::filesystem::path& pt, const std::filesystem::path& labels,
                        int n_labels) {
  const std::string script =
      "import torch, sys\n"
      "class M(torch.nn.Module):\n"
      "    def forward(self, x):\n"
      "        r = x[:, 0].mean(); g = x[:, 1].mean()\n"
      "        return (torch.stack([r - g, g - r, torch.tensor(-5.0)]) * 10).unsqueeze(0)\n"
      "torch.jit.script(M()).save(sys.argv[1])\n";
  smartway::testing::writeText(pt.string() + ".py", script);
  const auto r = smartway::testing::runCommand(smartway::testing::python() + " " + pt.string() +
                                               ".py " + pt.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string text;
  for (int i = 0; i < n_labels; ++i)
    text += std::vector<std::string>{"red thing", "green thing", "never", "extra"}[i] + "\n";
  smartway::testing::writeText(labels, text);
}

TaggerConfig torchscriptConfig(const smartway::testing::TempDir& dir) {
  TaggerConfig c;
  c.type = TaggerType::kTorchscript;
  c.model = (dir / "tagger.pt").string();
  c.labels = (dir / "labels.txt").string();
  c.input_px = 32;
  return c;
}

TEST(Tagger, TorchScriptModelTagsTheCandidateImage) {
  smartway::testing::TempDir dir;
  exportTaggingModel(dir / "tagger.pt", dir / "labels.txt", 3);
  const auto tagger = makeTagger(torchscriptConfig(dir));
  EXPECT_TRUE(tagger->needsImage());
  core::ImageU8 red(40, 30, 3, 0), green(40, 30, 3, 0);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 40; ++x) {
      red.at(x, y, 0) = 230;
      green.at(x, y, 1) = 230;
    }
  }
  EXPECT_EQ(tagger->tags({nullptr, {}, 90, &red}), std::vector<std::string>{"red thing"});
  EXPECT_EQ(tagger->tags({nullptr, {}, 90, &green}), std::vector<std::string>{"green thing"});
  EXPECT_THROW(tagger->tags({nullptr, {}, 90, nullptr}), core::InputError);
}

// A tag on a worker's thread leaves it no idle OpenMP pool (the predictor service's regions would
// run throttled beside one): a 384 px input makes the preprocessing open two-thread regions, and
// the thread count comes back to what it was.
TEST(Tagger, TaggingLeavesTheCallingThreadNoIdlePool) {
  smartway::testing::TempDir dir;
  exportTaggingModel(dir / "tagger.pt", dir / "labels.txt", 3);
  auto config = torchscriptConfig(dir);
  config.input_px = 384;
  const auto tagger = makeTagger(config);
  core::ImageU8 red(400, 300, 3, 0);
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) red.at(x, y, 0) = 230;
  size_t before = 0, after = 0;
  std::vector<std::string> tags;
  std::thread worker([&] {
    at::set_num_threads(2);
    before = smartway::testing::processThreads();
    tags = tagger->tags({nullptr, {}, 90, &red});
    after = smartway::testing::processThreadsSettledTo(before);
  });
  worker.join();
  EXPECT_EQ(tags, std::vector<std::string>{"red thing"});
  EXPECT_EQ(after, before);
}

TEST(Tagger, AModelAndLabelListThatDisagreeAreRefused) {
  smartway::testing::TempDir dir;
  exportTaggingModel(dir / "tagger.pt", dir / "labels.txt", 4);
  auto c = torchscriptConfig(dir);
  try {
    makeTagger(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outputs 3 scores but"), std::string::npos) << e.what();
  }
  smartway::testing::writeText(dir / "junk.pt", "not a model");
  c.model = (dir / "junk.pt").string();
  EXPECT_THROW(makeTagger(c), core::InputError);
  // A truncated model stops at the archive check, before LibTorch reads it.
  const std::string model = core::readFile(dir / "tagger.pt");
  smartway::testing::writeText(dir / "cut.pt", model.substr(0, model.size() - 200));
  c.model = (dir / "cut.pt").string();
  try {
    makeTagger(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tagger.model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  const auto cfg = core::Config::fromString("tagger: {type: torchscript}");
  EXPECT_THROW(TaggerConfig::fromConfig(cfg.root().section("tagger")), core::ConfigError);
}

}  // namespace
}  // namespace smartway::nav

namespace smartway::nav {
namespace {
// RAM++ as SmartWay uses it: scripts/export_ram.py on a stand-in with RAM++'s interface, then the
// TorchScript tagger with its tag list, per-class thresholds, delete list, tag-list order and no
// cap gives exactly the stand-in's own generate_tag string (joined " | " as the prompt joins
// tags), on images preprocessed as SmartWay does (/255, bilinear to 384, ImageNet normalisation).
TEST(Tagger, RamPlusExportTagsAsGenerateTagDoes) {
  smartway::testing::TempDir dir;
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() +
      " scripts/export_ram.py --module tests/nav/data/ram_standin.py --out " +
      (dir / "ram").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto cfg = core::Config::fromString(
      "type: torchscript\nmodel: " + (dir / "ram.pt").string() + "\nlabels: " +
      (dir / "ram_tags.txt").string() + "\nthresholds: " + (dir / "ram_thresholds.txt").string() +
      "\ndelete: " + (dir / "ram_delete.txt").string() + "\norder: label_list\nmax_tags: 0\n");
  const auto tagger = makeTagger(TaggerConfig::fromConfig(cfg.root()));
  std::mt19937 rng(11);
  std::string script =
      "import sys, torch, torch.nn.functional as F; sys.path.insert(0, 'tests/nav/data'); import "
      "ram_standin; "
      "from PIL import Image; import numpy as np; m = ram_standin.ram_plus(); m.eval(); out = []\n";
  std::vector<std::string> got;
  std::set<std::string> distinct;
  for (int k = 0; k < 6; ++k) {
    core::ImageU8 img(40 + 8 * k, 40 + 8 * k, 3);
    for (auto& v : img.data)
      v = static_cast<uint8_t>(std::min<int>(255, static_cast<int>(rng() % 256) * (k + 1) / 4));
    const auto png = dir / ("view" + std::to_string(k) + ".png");
    core::writePng(png, img);
    std::string joined;
    for (const auto& t : tagger->tags({nullptr, {}, 90, &img}))
      joined += (joined.empty() ? "" : " | ") + t;
    got.push_back(joined);
    distinct.insert(joined);
    script += "x = torch.from_numpy(np.array(Image.open('" + png.string() +
              "').convert('RGB'))).permute(2, 0, 1).float().unsqueeze(0) / 255.0\n"
              "x = F.interpolate(x, size=(384, 384), mode='bilinear', align_corners=False)\n"
              "x = (x - torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1)) / "
              "torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1)\n"
              "with torch.no_grad(): out.append(m.generate_tag(x)[0][0])\n";
  }
  script += "open(sys.argv[1], 'w').write('\\n'.join(out) + '\\n')\n";
  core::writeFileAtomic(dir / "reference.py", script);
  const auto ref = smartway::testing::runCommand(smartway::testing::python() + " " +
                                                 (dir / "reference.py").string() + " " +
                                                 (dir / "want.txt").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  std::ifstream in(dir / "want.txt");
  for (const auto& g : got) {
    std::string want;
    std::getline(in, want);
    EXPECT_EQ(g, want);
    EXPECT_EQ(g.find("thing3"), std::string::npos);  // deleted
  }
  EXPECT_GE(distinct.size(), 3u);  // the images change the tags
  // A threshold file longer than the tag list, or a deleted tag not in it, is bad input.
  core::writeFileAtomic(dir / "bad_delete.txt", "nothing\n");
  const auto bad =
      core::Config::fromString("type: torchscript\nmodel: " + (dir / "ram.pt").string() +
                               "\nlabels: " + (dir / "ram_tags.txt").string() +
                               "\ndelete: " + (dir / "bad_delete.txt").string() + "\n");
  EXPECT_THROW(makeTagger(TaggerConfig::fromConfig(bad.root())), core::InputError);
}
}  // namespace
}  // namespace smartway::nav
