#include "core/result_settings.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/json_io.h"
#include "testing/support.h"

namespace smartway::core {
namespace {
namespace fs = std::filesystem;
using smartway::testing::TempDir;
using smartway::testing::writeText;

// The settings of a config whose every key was read, as an app leaves it.
std::map<std::string, std::string> settingsOf(const std::string& yaml,
                                              const ResultSettingsOptions& o) {
  const auto config = Config::fromString(yaml);
  const auto root = config.root();
  root.getInt("workers", 1);
  root.getString("checkpoint", "");
  root.section("nav").getString("type", "");
  root.section("nav").getDoubles("radii", {});
  root.section("vis").getInt("count", 0);
  root.section("vis").getInt("px", 0);
  return resultSettings(config, o);
}

ResultSettingsOptions options() {
  ResultSettingsOptions o;
  o.results_file = "results.jsonl";
  o.free_keys = {"workers", "vis"};
  o.content_keys = {"checkpoint"};
  return o;
}

constexpr auto failureOf = smartway::testing::messageOf<InputError>;

TEST(ResultSettings, FreeKeysAndSectionsAreLeftOutAndDefaultsCount) {
  const auto s = settingsOf("workers: 4\nvis: {count: 3}\nnav: {radii: [1, 2.5]}\n", options());
  EXPECT_EQ(s, (std::map<std::string, std::string>{
                   {"checkpoint", ""}, {"nav.type", ""}, {"nav.radii", "[1, 2.5]"}}));
  EXPECT_EQ(settingsOf("workers: 1\nnav: {radii: [1, 2.5]}\n", options()), s);
  EXPECT_NE(settingsOf("nav: {type: oracle, radii: [1, 2.5]}\n", options()), s);
}

TEST(ResultSettings, AContentKeyCountsTheBytesNotThePath) {
  TempDir dir;
  writeText(dir / "a.pt", "weights one");
  writeText(dir / "moved" / "b.pt", "weights one");
  const auto at = [&](const fs::path& p) {
    return settingsOf("checkpoint: " + p.string() + "\n", options()).at("checkpoint");
  };
  EXPECT_EQ(at(dir / "a.pt"), "11 bytes, fnv1a64 " + Fnv1a64().addWords("weights one", 11).hex());
  EXPECT_EQ(at(dir / "moved" / "b.pt"), at(dir / "a.pt"));  // moved: the same
  writeText(dir / "a.pt", "weights two");                   // retrained in place: not
  EXPECT_NE(at(dir / "a.pt"), at(dir / "moved" / "b.pt"));
  EXPECT_EQ(at(dir / "missing.pt"), (dir / "missing.pt").string());
}

// A file no key names (a scene's navmesh) counts by its bytes; its absence is a setting too.
TEST(ResultSettings, AContentFileCountsItsBytesAndItsAbsence) {
  TempDir dir;
  auto o = options();
  o.content_files["navmesh of house_0"] = dir / "house_0.navmesh";
  const auto navmesh = [&] { return settingsOf("", o).at("navmesh of house_0"); };
  EXPECT_EQ(navmesh(), "no file");
  writeText(dir / "house_0.navmesh", "tiles");
  EXPECT_EQ(navmesh(), "5 bytes, fnv1a64 " + Fnv1a64().addWords("tiles", 5).hex());
  writeText(dir / "house_0.navmesh", "other tiles");
  EXPECT_EQ(navmesh(), "11 bytes, fnv1a64 " + Fnv1a64().addWords("other tiles", 11).hex());
}

TEST(ResultSettings, AFolderCountsItsFilesByRelativeName) {
  TempDir dir;
  for (const char* root : {"x", "y"}) {
    writeText(dir / root / "system.txt", "You navigate.");
    writeText(dir / root / "sub" / "step.txt", "Choose.");
  }
  const auto at = [&](const std::string& root) {
    return settingsOf("checkpoint: " + (dir / root).string() + "\n", options()).at("checkpoint");
  };
  EXPECT_EQ(at("x"), at("y"));
  writeText(dir / "y" / "sub" / "step.txt", "Choose one.");
  EXPECT_NE(at("x"), at("y"));
  fs::rename(dir / "x" / "sub" / "step.txt", dir / "x" / "sub" / "step2.txt");  // a renamed prompt
  writeText(dir / "y" / "sub" / "step.txt", "Choose.");
  EXPECT_NE(at("x"), at("y"));
}

TEST(ResultSettings, ResultsUnderOtherSettingsAreRefusedAndNothingChanges) {
  TempDir dir;
  const auto o = options();
  const auto oracle = settingsOf("nav: {type: oracle}\n", o);
  guardResultSettings(dir.path(), o, oracle);  // no results yet: records the settings
  ASSERT_TRUE(fs::exists(dir / kResultSettingsFile));
  guardResultSettings(dir.path(), o,
                      settingsOf("nav: {type: mllm}\n", o));  // still none: starts over
  writeText(dir / "results.jsonl", "{\"id\": 1}\n");
  const auto record = readFile(dir / kResultSettingsFile);
  const auto why = failureOf([&] { guardResultSettings(dir.path(), o, oracle); });
  EXPECT_NE(why.find("nav.type: mllm -> oracle"), std::string::npos) << why;
  EXPECT_NE(why.find("1 differ"), std::string::npos) << why;
  EXPECT_NE(why.find("delete " + (dir / "results.jsonl").string()), std::string::npos) << why;
  EXPECT_EQ(readFile(dir / kResultSettingsFile), record);
  // The same settings, and free keys changed: resumed.
  EXPECT_EQ(failureOf([&] {
              guardResultSettings(dir.path(), o, settingsOf("workers: 8\nnav: {type: mllm}\n", o));
            }),
            "");
}

TEST(ResultSettings, AWarningPolicyResumesAndRecordsTheNewSettings) {
  TempDir dir;
  auto o = options();
  o.refuse_other_settings = false;
  guardResultSettings(dir.path(), o, {{"lr", "0.0001"}});
  writeText(dir / "results.jsonl", "{}\n");
  EXPECT_EQ(failureOf([&] { guardResultSettings(dir.path(), o, {{"lr", "0.0002"}}); }), "");
  EXPECT_EQ(readJson(dir / kResultSettingsFile).at("settings").at("lr"), "0.0002");
}

TEST(ResultSettings, NoResultsFileMeansTheRunStartsOver) {
  TempDir dir;
  auto o = options();
  guardResultSettings(dir.path(), o, {{"lr", "0.0001"}});
  writeText(dir / "results.jsonl", "{}\n");
  o.results_file = "";  // e.g. train_waypoint without --resume: the folder's files do not count
  EXPECT_EQ(failureOf([&] { guardResultSettings(dir.path(), o, {{"lr", "0.0002"}}); }), "");
  o.results_file = "shards";  // a folder: results once it holds a file
  fs::create_directories(dir / "shards" / "train");
  EXPECT_EQ(failureOf([&] { guardResultSettings(dir.path(), o, {{"lr", "0.0001"}}); }), "");
  writeText(dir / "shards" / "train" / "a.h5", "x");
  EXPECT_NE(failureOf([&] { guardResultSettings(dir.path(), o, {{"lr", "0.0003"}}); }), "");
}

TEST(ResultSettings, AKeyOnlyOneSideKnowsIsAVersionChangeNotARefusal) {
  TempDir dir;
  const auto o = options();
  writeText(dir / "results.jsonl", "{}\n");
  writeJsonAtomic(dir / kResultSettingsFile,
                  {{"settings", {{"nav.type", "oracle"}, {"nav.retired", "3"}}}});
  auto now = settingsOf("nav: {type: oracle}\n", o);  // also nav.radii and checkpoint: new
  EXPECT_EQ(failureOf([&] { guardResultSettings(dir.path(), o, now); }), "");
  EXPECT_EQ(readJson(dir / kResultSettingsFile).at("settings").at("nav.radii"), "[]");
}

TEST(ResultSettings, ResultsWithoutARecordResumeAndARecordIsWritten) {
  TempDir dir;
  writeText(dir / "results.jsonl", "{}\n");
  guardResultSettings(dir.path(), options(), {{"nav.type", "oracle"}});
  EXPECT_EQ(readJson(dir / kResultSettingsFile).at("settings").at("nav.type"), "oracle");
}

TEST(ResultSettings, ACorruptRecordIsInputError) {
  TempDir dir;
  writeText(dir / "results.jsonl", "{}\n");
  writeText(dir / kResultSettingsFile, "{\"settings\": [1, 2]}");
  const auto why = failureOf([&] { guardResultSettings(dir.path(), options(), {}); });
  EXPECT_NE(why.find("is not a settings record"), std::string::npos) << why;
  writeText(dir / kResultSettingsFile, "{\"sett");
  EXPECT_NE(failureOf([&] { guardResultSettings(dir.path(), options(), {}); }), "");
}

}  // namespace
}  // namespace smartway::core
