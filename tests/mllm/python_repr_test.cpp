#include "mllm/python_repr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::mllm {
namespace {

TEST(PythonRepr, QuotesAndEscapesAsCPython) {
  EXPECT_EQ(pythonRepr("stop"), "'stop'");
  EXPECT_EQ(pythonRepr("it's"), "\"it's\"");
  EXPECT_EQ(pythonRepr("say \"A\" it's"), "'say \"A\" it\\'s'");
  EXPECT_EQ(pythonRepr("a\\b\nc\td\x01"), "'a\\\\b\\nc\\td\\x01'");
  EXPECT_EQ(pythonRepr("caf\xc3\xa9"), "'caf\xc3\xa9'");
  EXPECT_EQ(pythonListRepr({"A. stop", "B. go"}), "['A. stop', 'B. go']");
  EXPECT_EQ(pythonListRepr({}), "[]");
}

// Python's str() of a parsed value, against Python itself on fixed texts, on 400 random values of
// every JSON type (strings with quotes, escapes, non-ASCII and non-printable characters; ints;
// floats of every magnitude; nesting; keys in reply order) and on every code point pythonRepr
// escapes, with its neighbours.
TEST(PythonRepr, StrOfJsonIsWhatPythonPrints) {
  EXPECT_EQ(pythonStrOfJson(R"("1. pass the sofa")"), "1. pass the sofa");
  EXPECT_EQ(pythonStrOfJson(R"(["a", "it's"])"), R"(['a', "it's"])");
  EXPECT_EQ(pythonStrOfJson(R"({"b": 1, "a": [true, null, 1.5]})"),
            "{'b': 1, 'a': [True, None, 1.5]}");
  EXPECT_EQ(pythonStrOfJson("1E2"), "100.0");
  EXPECT_EQ(pythonStrOfJson("1e16"), "1e+16");
  EXPECT_EQ(pythonStrOfJson("1e15"), "1000000000000000.0");
  EXPECT_EQ(pythonStrOfJson("0.0001"), "0.0001");
  EXPECT_EQ(pythonStrOfJson("0.00001"), "1e-05");
  EXPECT_EQ(pythonStrOfJson("-0.0"), "-0.0");
  EXPECT_EQ(pythonStrOfJson("-0"), "0");
  EXPECT_EQ(pythonStrOfJson(R"(["caf\u00e9 \u00a0\u200b"])"), "['caf\xc3\xa9 \\xa0\\u200b']");
  EXPECT_THROW(pythonStrOfJson("{"), core::InputError);

  std::mt19937 rng(7);
  const std::vector<std::string> pieces{
      "a",       "Z",       " ",       "'",       "\\\"",    "\\\\",    "\\n",     "\\t",
      "\\u0001", "\\u007f", "\\u0085", "\\u00a0", "\\u00ad", "\\u00e9", "\\u2014", "\\u2019",
      "\\u200b", "\\u2028", "\\u202f", "\\u3000", "\\ue000", "\\ufeff", "\\u4e2d", "\\ud83d\\ude00",
      "plan",    "1."};
  const auto text = [&] {
    std::string t = "\"";
    for (int k = static_cast<int>(rng() % 6); k > 0; --k) t += pieces[rng() % pieces.size()];
    return t + "\"";
  };
  std::function<std::string(int)> value = [&](int depth) -> std::string {
    switch (rng() % (depth > 2 ? 5 : 7)) {
      case 0: return text();
      case 1: return std::to_string(static_cast<int64_t>(rng()) * (rng() % 2 ? 1 : -1));
      case 2: {
        char buf[48];
        const double x = (static_cast<double>(rng()) / 4294967296.0) *
                         std::pow(10.0, static_cast<int>(rng() % 61) - 30);
        std::snprintf(buf, sizeof buf, "%.*g", static_cast<int>(1 + rng() % 17),
                      rng() % 4 ? x : -x);
        return buf;
      }
      case 3: return rng() % 2 ? "true" : "false";
      case 4: return "null";
      case 5: {
        std::string out = "[";
        for (int k = static_cast<int>(rng() % 4); k > 0; --k)
          out += (out.size() > 1 ? ", " : "") + value(depth + 1);
        return out + "]";
      }
      default: {
        std::string out = "{";
        for (int k = static_cast<int>(rng() % 4); k > 0; --k)
          out += (out.size() > 1 ? ", " : "") + text() + ": " + value(depth + 1);
        return out + "}";
      }
    }
  };
  std::vector<std::string> values;
  for (int k = 0; k < 400; ++k) values.push_back(value(0));
  // Every code point of the escaped ranges, each with its printable neighbours.
  const std::vector<std::pair<uint32_t, uint32_t>> ranges{
      {0x7f, 0xa1},     {0xac, 0xae},     {0x61b, 0x61d},   {0x167f, 0x1681},
      {0x180d, 0x180f}, {0x2000, 0x2010}, {0x2027, 0x2030}, {0x205e, 0x2070},
      {0x3000, 0x3001}, {0xe000, 0xf900}, {0xfeff, 0xfeff}, {0xfff9, 0xfffc}};
  for (const auto& [lo, hi] : ranges) {
    std::string list = "[";
    for (uint32_t cp = lo; cp <= hi; ++cp) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "\"\\u%04x\"", static_cast<unsigned>(cp));
      list += (cp == lo ? "" : ", ") + std::string(buf);
    }
    values.push_back(list + "]");
  }
  smartway::testing::TempDir dir;
  std::string lines;
  for (const auto& v : values) lines += v + "\n";
  smartway::testing::writeText(dir / "values.jsonl", lines);
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() +
      " -c 'import json, sys\nfor line in open(sys.argv[1], encoding=\"utf-8\"): "
      "print(json.dumps(str(json.loads(line))))' " +
      (dir / "values.jsonl").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream want(r.output);
  int compared = 0;
  for (const auto& v : values) {
    std::string line;
    ASSERT_TRUE(std::getline(want, line)) << "python printed fewer lines than values";
    EXPECT_EQ(pythonStrOfJson(v), nlohmann::json::parse(line).get<std::string>()) << v;
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(values.size()));
}

}  // namespace
}  // namespace smartway::mllm
