// The layer table (lib/layers.md) holds: every project #include in lib/ and apps/ names a layer
// the including code may use, and every header of a layer opens with the layer's purpose.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace smartway {
namespace {
namespace fs = std::filesystem;

using LayerTable = std::map<std::string, std::set<std::string>>;  // layer -> layers it may use

LayerTable readLayerTable() {
  LayerTable table;
  std::ifstream in("lib/layers.md");
  const std::regex row(R"(^\| `([a-z]+)` \| ([^|]*)\|)"), name("`([a-z]+)`");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, row)) continue;
    auto& uses = table[m[1]];
    const std::string cell = m[2];
    for (std::sregex_iterator it(cell.begin(), cell.end(), name), end; it != end; ++it)
      uses.insert((*it)[1]);
  }
  return table;
}

// The layers a file's "layer/..." includes name.
std::vector<std::pair<int, std::string>> includedLayers(const fs::path& file,
                                                        const LayerTable& table) {
  std::vector<std::pair<int, std::string>> out;
  std::ifstream in(file);
  const std::regex include(R"(^\s*#\s*include\s+"([a-z_]+)/)");
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    std::smatch m;
    if (std::regex_search(line, m, include) && table.count(m[1])) out.push_back({number, m[1]});
  }
  return out;
}

TEST(Layers, TableIsReadable) {
  const auto table = readLayerTable();
  EXPECT_GE(table.size(), 6u);
  EXPECT_TRUE(table.at("core").empty());
  EXPECT_EQ(table.at("train"), (std::set<std::string>{"core", "data", "model", "eval"}));
  // The episode loop never knows the LLM; the MLLM navigator never knows runs or the renderer.
  EXPECT_FALSE(table.at("nav").count("llm") || table.at("nav").count("mllm"));
  EXPECT_EQ(table.at("mllm"), (std::set<std::string>{"core", "eval", "nav", "llm"}));
  EXPECT_TRUE(table.at("runs").count("mllm"));
  for (const auto& [layer, uses] : table)
    for (const auto& u : uses) EXPECT_TRUE(table.count(u)) << layer << " uses unknown layer " << u;
}

TEST(Layers, LibraryIncludesFollowTheTable) {
  const auto table = readLayerTable();
  int checked = 0;
  for (const auto& dir : fs::directory_iterator("lib")) {
    if (!dir.is_directory()) continue;
    const std::string layer = dir.path().filename().string();
    ASSERT_TRUE(table.count(layer)) << "lib/" << layer << " is not in lib/layers.md";
    for (const auto& f : fs::directory_iterator(dir.path())) {
      const auto ext = f.path().extension();
      if (ext != ".h" && ext != ".cpp") continue;
      for (const auto& [line, used] : includedLayers(f.path(), table)) {
        ++checked;
        EXPECT_TRUE(used == layer || table.at(layer).count(used))
            << f.path().string() << ":" << line << ": layer " << layer << " may not include "
            << used << "/";
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Layers, AppsIncludeOnlyWhatTheyLink) {
  const auto table = readLayerTable();
  std::ifstream in("apps/CMakeLists.txt");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::regex app(R"(smartway_app\((\w+)([^)]*)\))"), dep(R"(smartway_([a-z]+))");
  int apps = 0;
  for (std::sregex_iterator it(s.begin(), s.end(), app), end; it != end; ++it) {
    const std::string name = (*it)[1], args = (*it)[2];
    std::set<std::string> allowed;
    std::vector<std::string> todo;
    for (std::sregex_iterator d(args.begin(), args.end(), dep); d != end; ++d)
      todo.push_back((*d)[1]);
    while (!todo.empty()) {  // what the linked layers bring with them
      const std::string l = todo.back();
      todo.pop_back();
      if (!table.count(l) || !allowed.insert(l).second) continue;
      for (const auto& u : table.at(l)) todo.push_back(u);
    }
    const fs::path source = fs::path("apps") / (name + ".cpp");
    ASSERT_TRUE(fs::exists(source)) << source;
    for (const auto& [line, used] : includedLayers(source, table))
      EXPECT_TRUE(allowed.count(used))
          << source.string() << ":" << line << ": " << name << " links no " << used;
    ++apps;
  }
  EXPECT_GE(apps, 7);
}

TEST(Layers, EveryHeaderOpensWithItsLayer) {
  for (const auto& dir : fs::directory_iterator("lib")) {
    if (!dir.is_directory()) continue;
    const std::string layer = dir.path().filename().string();
    for (const auto& f : fs::directory_iterator(dir.path())) {
      if (f.path().extension() != ".h") continue;
      std::ifstream in(f.path());
      std::string first, second;
      std::getline(in, first);
      std::getline(in, second);
      EXPECT_EQ(first, "#pragma once") << f.path();
      EXPECT_EQ(second.rfind("// Layer " + layer + ": ", 0), 0u)
          << f.path() << " should say what layer " << layer << " is for and never does";
    }
  }
}

}  // namespace
}  // namespace smartway
