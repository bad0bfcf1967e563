#include "core/config.h"

#include <gtest/gtest.h>

#include "testing/support.h"

namespace smartway::core {
namespace {

constexpr auto errorOf = smartway::testing::messageOf<ConfigError>;

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(Config, ReadsTypedValues) {
  const auto cfg = Config::fromString("a: {b: 2.5, n: 3, flag: true, name: x, list: [1, 2]}");
  const auto a = cfg.root().section("a");
  EXPECT_DOUBLE_EQ(a.getDouble("b", 0), 2.5);
  EXPECT_EQ(a.getInt("n", 0), 3);
  EXPECT_TRUE(a.getBool("flag", false));
  EXPECT_EQ(a.getString("name", ""), "x");
  EXPECT_EQ(a.getInts("list", {}), (std::vector<int>{1, 2}));
  EXPECT_NO_THROW(cfg.checkAllKeysUsed());
}

TEST(Config, DefaultsApplyAndAreResolved) {
  const auto cfg = Config::fromString("a: {}");
  EXPECT_DOUBLE_EQ(cfg.root().section("a").getDouble("lr", 1e-6), 1e-6);
  EXPECT_TRUE(contains(cfg.resolvedYaml(), "lr"));
}

TEST(Config, ResolvedLeavesAreTheValuesUsedFlattened) {
  const auto cfg = Config::fromString("a: {b: 2, list: [1, 2.5]}\nc: {}\nunread: 1\n");
  cfg.root().section("a").getInt("b", 0);
  cfg.root().section("a").getDoubles("list", {});
  cfg.root().section("a").getString("name", "x y");  // a default counts as used
  cfg.root().section("c").getStrings("none", {});
  EXPECT_EQ(cfg.resolvedLeaves(),
            (std::map<std::string, std::string>{
                {"a.b", "2"}, {"a.list", "[1, 2.5]"}, {"a.name", "x y"}, {"c.none", "[]"}}));
}

TEST(Config, UnknownKeyNamesPathAndFile) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "train.yaml", "optim: {lr: 0.1, wieght_decay: 0.01}\n");
  const auto cfg = Config::fromFile((dir / "train.yaml").string());
  const auto optim = cfg.root().section("optim");
  optim.getDouble("lr", 0);
  optim.getDouble("weight_decay", 0);
  const std::string msg = errorOf([&] { cfg.checkAllKeysUsed(); });
  EXPECT_TRUE(contains(msg, "'optim.wieght_decay'")) << msg;
  EXPECT_TRUE(contains(msg, "train.yaml")) << msg;
  EXPECT_TRUE(contains(msg, "did you mean 'optim.weight_decay'")) << msg;
}

TEST(Config, WrongTypeNamesPathAndFile) {
  const auto cfg = Config::fromString("optim: {lr: fast}", "train.yaml");
  const std::string msg = errorOf([&] { cfg.root().section("optim").getDouble("lr", 0); });
  EXPECT_TRUE(contains(msg, "'optim.lr'")) << msg;
  EXPECT_TRUE(contains(msg, "train.yaml")) << msg;
  EXPECT_TRUE(contains(msg, "expected a number")) << msg;
}

TEST(Config, IntegerFieldRejectsFraction) {
  const auto cfg = Config::fromString("epochs: 2.5");
  EXPECT_THROW(cfg.root().getInt("epochs", 1), ConfigError);
}

TEST(Config, OutOfRangeNamesBounds) {
  const auto cfg = Config::fromString("batch: 0");
  const std::string msg = errorOf([&] { cfg.root().getInt("batch", 8, Bounds::between(1, 4096)); });
  EXPECT_TRUE(contains(msg, "'batch'")) << msg;
  EXPECT_TRUE(contains(msg, "value 0 is outside [1, 4096]")) << msg;
}

TEST(Config, OutOfRangeFractionReadsAsWritten) {
  const auto cfg = Config::fromString("ambient: 1.35");
  const std::string msg =
      errorOf([&] { cfg.root().getDouble("ambient", 0.35, Bounds::between(0, 1)); });
  EXPECT_TRUE(contains(msg, "value 1.35 is outside [0, 1]")) << msg;
}

TEST(Config, SectionThatIsNotAMap) {
  const auto cfg = Config::fromString("camera: 3");
  EXPECT_THROW(cfg.root().section("camera"), ConfigError);
}

TEST(Config, RequiredKeyMissing) {
  const auto cfg = Config::fromString("a: {}");
  const std::string msg = errorOf([&] { cfg.root().section("a").requireString("scene"); });
  EXPECT_TRUE(contains(msg, "'a.scene'")) << msg;
  EXPECT_TRUE(contains(msg, "missing")) << msg;
}

TEST(Config, ChoiceListsAlternatives) {
  const auto cfg = Config::fromString("fusion: concat_mlp");
  const std::string msg = errorOf([&] {
    cfg.root().getChoice("fusion", "cwp", {"cwp", "cross_attention", "depth_only"});
  });
  EXPECT_TRUE(contains(msg, "cross_attention")) << msg;
}

TEST(Config, OverridesApplyOverFileValues) {
  const auto cfg =
      Config::fromString("optim: {lr: 0.1}", "x.yaml", {"optim.lr=0.5", "optim.batch=64"});
  EXPECT_DOUBLE_EQ(cfg.root().section("optim").getDouble("lr", 0), 0.5);
  EXPECT_EQ(cfg.root().section("optim").getInt("batch", 1), 64);
}

TEST(Config, OverrideCreatesSectionsAndParsesYaml) {
  const auto cfg = Config::empty({"model.sizes=[1, 2, 3]", "model.bf16=true"});
  const auto model = cfg.root().section("model");
  EXPECT_EQ(model.getInts("sizes", {}), (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(model.getBool("bf16", false));
}

TEST(Config, OverrideErrorsNameTheFlag) {
  const std::string bad_type =
      errorOf([] { Config::empty({"optim.lr=abc"}).root().section("optim").getDouble("lr", 0); });
  EXPECT_TRUE(contains(bad_type, "--set optim.lr=abc")) << bad_type;
  EXPECT_THROW(Config::empty({"novalue"}), ConfigError);
  EXPECT_THROW(Config::fromString("a: 3", "x", {"a.b=1"}), ConfigError);  // a is not a section
  const std::string unknown = errorOf([] { Config::empty({"typo=1"}).checkAllKeysUsed(); });
  EXPECT_TRUE(contains(unknown, "'typo'")) << unknown;
  EXPECT_TRUE(contains(unknown, "--set typo=1")) << unknown;
}

TEST(Config, IncludeMergesWithSiblingsOverriding) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "camera/base.yaml",
                               "height: 1.25\nrgb: {width: 224, hfov: 90}\n");
  smartway::testing::writeText(dir / "run/main.yaml",
                               "camera:\n  include: ../camera/base.yaml\n  rgb: {width: 64}\n");
  const auto cfg = Config::fromFile((dir / "run/main.yaml").string());
  const auto cam = cfg.root().section("camera");
  EXPECT_DOUBLE_EQ(cam.getDouble("height", 0), 1.25);
  EXPECT_EQ(cam.section("rgb").getInt("width", 0), 64);
  EXPECT_EQ(cam.section("rgb").getInt("hfov", 0), 90);
  // A bad value from the included file is reported against that file.
  smartway::testing::writeText(dir / "camera/base.yaml", "height: tall\n");
  const auto bad = Config::fromFile((dir / "run/main.yaml").string());
  const std::string msg = errorOf([&] { bad.root().section("camera").getDouble("height", 0); });
  EXPECT_TRUE(contains(msg, "base.yaml")) << msg;
}

TEST(Config, MissingIncludeAndMissingFile) {
  EXPECT_THROW(Config::fromString("a: {include: /nonexistent.yaml}"), ConfigError);
  EXPECT_THROW(Config::fromFile("/nonexistent/config.yaml"), ConfigError);
}

TEST(Config, InvalidYamlNamesTheFile) {
  const std::string msg = errorOf([] { Config::fromString("a: [1, 2", "broken.yaml"); });
  EXPECT_TRUE(contains(msg, "broken.yaml")) << msg;
}

TEST(Config, UnknownSectionFromSetNamesTheFlag) {
  // A whole unknown section that only --set introduced is blamed on the flag, not on the file.
  const std::string unknown = errorOf([] {
    Config::fromString("train: {epochs: 3}\n", "run.yaml", {"trian.epochs=4"}).checkAllKeysUsed();
  });
  EXPECT_TRUE(contains(unknown, "'trian' (from --set trian.epochs=4)")) << unknown;
  const std::string empty = errorOf([] { Config::empty({"model.nested.x=1"}).checkAllKeysUsed(); });
  EXPECT_TRUE(contains(empty, "'model' (from --set model.nested.x=1)")) << empty;
}

TEST(Config, AListOrMapAsAKeyIsAConfigError) {  // found by tests/fuzz/config_fuzz.cpp
  for (const std::string yaml : {"[z b]: 1\n", "a: {? [1, 2] : 3}\n", "x: {y: 1, {k: v}: 2}\n"})
    EXPECT_THROW(Config::fromString(yaml), ConfigError) << yaml;
}

}  // namespace
}  // namespace smartway::core
