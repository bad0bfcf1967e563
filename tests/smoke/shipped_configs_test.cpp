// Every shipped smoke config runs exactly as its comments say: each "# Run: " line of
// configs/smoke/*.yaml, from the project root, in file order (train_waypoint.yaml holds the
// build data -> train -> eval -> export chain), must exit 0.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "testing/support.h"

namespace smartway {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> runLines(const fs::path& config) {
  std::vector<std::string> lines;
  std::ifstream in(config);
  const std::string marker = "# Run: ";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(marker, 0) == 0) lines.push_back(line.substr(marker.size()));
  return lines;
}

TEST(ShippedConfigs, EverySmokeConfigRunsAsDocumented) {
  const auto assets = smartway::testing::sharedData("scenes/habitat_test_assets");
  if (assets.empty())
    GTEST_SKIP()
        << "render_pano's documented command needs habitat's test assets (../shared/data here)";
  // The documented place of the assets is data/scenes/habitat_test_assets (a user puts them
  // there); the test links it to the shared copy when it is not there yet.
  const fs::path documented = "data/scenes/habitat_test_assets";
  if (!fs::exists(documented)) {
    fs::create_directories(documented.parent_path());
    fs::create_directory_symlink(fs::absolute(assets), documented);
  }
  // The commands say build/bin/...; point that at this build's binaries.
  const fs::path build = smartway::testing::binDir().parent_path();
  ASSERT_TRUE(fs::exists(build / "bin")) << build;
  std::vector<fs::path> configs;
  for (const auto& e : fs::directory_iterator("configs/smoke")) configs.push_back(e.path());
  std::sort(configs.begin(), configs.end());
  std::set<std::string> exercised;
  for (const auto& config : configs) {
    // A config without "Run:" lines of its own is run by another's (e.g. gen_episodes.yaml).
    for (auto line : runLines(config)) {
      const std::string out = line.substr(line.rfind("--out ") + 6);
      ASSERT_EQ(out.rfind("runs/smoke_", 0), 0u) << "smoke outputs go to runs/smoke_*: " << line;
      fs::remove_all(out);  // every run starts clean; the chain builds its own data first
      if (build != smartway::testing::projectRoot() / "build")
        line.replace(0, std::string("build/bin/").size(), (build / "bin/").string());
      const auto r = smartway::testing::runCommand(line);
      ASSERT_EQ(r.exit_code, 0) << line << "\n" << r.output;
      for (const auto& c : configs)
        if (line.find(c.filename().string()) != std::string::npos)
          exercised.insert(c.filename().string());
    }
  }
  for (const auto& c : configs)
    EXPECT_TRUE(exercised.count(c.filename().string())) << c << " is never run";
  EXPECT_TRUE(fs::exists("runs/smoke_export/predictor.pt"));
  EXPECT_TRUE(fs::exists("runs/smoke_eval/metrics.json"));
}

}  // namespace
}  // namespace smartway
