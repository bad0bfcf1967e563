// No function in lib/ runs over 80 lines unless a comment right above it says why ("Long by
// design": opcode interpreters, linear checklists, tables). Functions are found as the formatter
// lays them out: a signature starting at column 0 (wrapped or not), the body closed by the next
// "}" at column 0; member functions defined inside a class body are not seen.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace smartway {
namespace {
namespace fs = std::filesystem;

constexpr int kMaxFunctionLines = 80;

struct LongFunction {
  std::string where;
  int lines;
  bool exempt;
};

std::vector<LongFunction> longFunctions(const fs::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto ends = [](const std::string& line, char ch) {
    return !line.empty() && line.back() == ch;
  };
  const std::regex not_function(R"(^(namespace|struct|class|enum|union|extern|template|using)\b)");
  std::vector<LongFunction> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& first = lines[i];
    if (first.empty() || !std::isalpha(static_cast<unsigned char>(first[0])) ||
        first.find('(') == std::string::npos || ends(first, ';') || ends(first, '}') ||
        std::regex_search(first, not_function))
      continue;
    size_t body = i;  // the signature may wrap: its body opens where a line ends with "{"
    while (body + 1 < lines.size() && body < i + 10 && !ends(lines[body], '{') &&
           !ends(lines[body], ';') && !ends(lines[body], '}'))
      ++body;
    if (!ends(lines[body], '{')) continue;
    size_t end = body + 1;
    while (end < lines.size() && lines[end].rfind('}', 0) != 0) ++end;
    const int length = static_cast<int>(end - i + 1);
    if (length > kMaxFunctionLines) {
      const bool exempt = i > 0 && lines[i - 1].find("Long by design") != std::string::npos;
      out.push_back({file.string() + ":" + std::to_string(i + 1), length, exempt});
    }
    i = end;
  }
  return out;
}

TEST(Functions, NoneInLibIsOverEightyLinesUnlessNamedLongByDesign) {
  int files = 0, exempt = 0;
  for (const auto& entry : fs::recursive_directory_iterator("lib")) {
    if (entry.path().extension() != ".cpp") continue;
    ++files;
    for (const auto& f : longFunctions(entry.path())) {
      EXPECT_TRUE(f.exempt) << f.where << ": " << f.lines << " lines (over " << kMaxFunctionLines
                            << "): cut it at its seams, or say above it why it is long by design";
      exempt += f.exempt;
    }
  }
  EXPECT_GT(files, 50);
  EXPECT_GE(exempt, 1);  // the scan finds long functions at all
}

}  // namespace
}  // namespace smartway
