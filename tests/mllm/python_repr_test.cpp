#include "mllm/python_repr.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "testing/support.h"

namespace smartway::mllm {
namespace {

// What json.loads reads beyond strict JSON, and what it refuses that nlohmann would read.
TEST(PythonRepr, LoadsWhatJsonLoadsReads) {
  EXPECT_EQ(pythonStrOfJson("[NaN, Infinity, -Infinity, 1e400, -1e400, 1e-400, -1e-400]"),
            "[nan, inf, -inf, inf, -inf, 0.0, -0.0]");
  EXPECT_EQ(pythonStrOfJson("[18446744073709551615, -9223372036854775808, 123456789012345678901]"),
            "[18446744073709551615, -9223372036854775808, 123456789012345678901]");
  EXPECT_EQ(pythonStrOfJson("-18446744073709551616"), "-18446744073709551616");
  EXPECT_EQ(pythonStrOfJson(R"({"a": 1, "b": 2, "a": {"NaN": "Infinity"}})"),
            "{'a': {'NaN': 'Infinity'}, 'b': 2}");
  EXPECT_EQ(pythonStrOfJson(R"( {"New Planning": "go \"NaN\" 1e400"} )"),
            "{'New Planning': 'go \"NaN\" 1e400'}");
  EXPECT_EQ(pythonStr(pythonJsonLoads(R"({"Action": NaN})")["Action"]), "nan");
  for (const char* bad : {"nan",     "-NaN",       "+1",   "01",       "1.",
                          ".5",      "1e",         "[1,]", "{NaN: 1}", "Infinit",
                          "NaN NaN", "--Infinity", "-",    "- 1",      "1.5.5",
                          "1NaN",    "[1.e5]",     "1e+",  "[1]2",     "\xEF\xBB\xBF{}",
                          "",        "\"a"})
    EXPECT_THROW(pythonJsonLoads(bad), core::InputError) << bad;
  EXPECT_THROW(pythonJsonLoads(std::string("1\0x", 3)), core::InputError);  // nlohmann: 1
  EXPECT_THROW(pythonJsonLoads(std::string("[1]\0", 4)), core::InputError);
  // A lone surrogate, which json.loads keeps and UTF-8 cannot hold, reads as U+FFFD.
  EXPECT_EQ(pythonJsonLoads(R"({"Thought": "\ud800", "Action": "B"})")["Action"], "B");
  EXPECT_EQ(pythonStrOfJson(R"(["\udc00"])"), "['\xEF\xBF\xBD']");
  EXPECT_NO_THROW(pythonJsonLoads(std::string(900, '[') + std::string(900, ']')));
  EXPECT_THROW(pythonJsonLoads(std::string(901, '[') + std::string(901, ']')), core::InputError);
  EXPECT_THROW(pythonJsonLoads(std::string(1000000, '[')), core::InputError);
}

TEST(PythonRepr, QuotesAndEscapesAsCPython) {
  EXPECT_EQ(pythonRepr("stop"), "'stop'");
  EXPECT_EQ(pythonRepr("it's"), "\"it's\"");
  EXPECT_EQ(pythonRepr("say \"A\" it's"), "'say \"A\" it\\'s'");
  EXPECT_EQ(pythonRepr("a\\b\nc\td\x01"), "'a\\\\b\\nc\\td\\x01'");
  EXPECT_EQ(pythonRepr("caf\xc3\xa9"), "'caf\xc3\xa9'");
  // Unassigned (U+0378), a format character beyond the BMP (U+E0001) and private use (U+F0000).
  EXPECT_EQ(pythonRepr("\xcd\xb8 \xf3\xa0\x80\x81 \xf3\xb0\x80\x80"),
            "'\\u0378 \\U000e0001 \\U000f0000'");
  EXPECT_EQ(pythonListRepr({"A. stop", "B. go"}), "['A. stop', 'B. go']");
  EXPECT_EQ(pythonListRepr({}), "[]");
}

// tests/mllm/python_str_reference.py ARGUMENT: its lines after the first, which names the
// Python's Unicode version; `skip` says why no comparison can hold where that is not the table's.
struct StrReference {
  std::istringstream lines;
  std::string failure;  // the script's output where it failed
  std::string skip;
};
StrReference runStrReference(const std::string& argument) {
  StrReference out;
  const auto r = smartway::testing::runCommand(smartway::testing::python() +
                                               " tests/mllm/python_str_reference.py " + argument);
  if (r.exit_code != 0) {
    out.failure = r.output.substr(0, 2000);
    return out;
  }
  out.lines.str(r.output);
  std::string version;
  std::getline(out.lines, version);
  if (version != pythonReprUnicodeVersion())
    out.skip = "this Python's Unicode is " + version + ", pythonRepr's table " +
               pythonReprUnicodeVersion() + " (scripts/gen_python_nonprintable.py)";
  return out;
}

// Python's str() of a parsed value, against Python itself on fixed texts, on 400 random values of
// every JSON type (strings with quotes, escapes, non-ASCII and non-printable characters; ints of
// any size; floats of every magnitude, NaN and the infinities; nesting; keys in reply order, some
// repeated) and on every code point pythonRepr escapes, with its neighbours.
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
      case 1: {  // ints of 1-40 digits (past 64 bits too), and json's float constants
        const std::vector<std::string> python_only{"NaN",       "Infinity", "-Infinity", "1e400",
                                                   "-2.5E+999", "1e-400",   "-1e-400"};
        if (rng() % 4 == 0) return python_only[rng() % python_only.size()];
        std::string digits = std::to_string(1 + rng() % 9);
        for (int k = static_cast<int>(rng() % 40); k > 0; --k) digits += std::to_string(rng() % 10);
        return (rng() % 2 ? "-" : "") + digits;
      }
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
        for (int k = static_cast<int>(rng() % 4); k > 0; --k)  // keys repeat now and then
          out += (out.size() > 1 ? ", " : "") + (rng() % 5 ? text() : "\"k\"") + ": " +
                 value(depth + 1);
        return out + "}";
      }
    }
  };
  std::vector<std::string> values;
  for (int k = 0; k < 400; ++k) values.push_back(value(0));
  // 600 of them edited at random, most into texts json.loads refuses: a refusal must match too.
  const std::vector<std::string> edits{"-", ".",  "e",  "+",   "NaN", "Infinity", "0",
                                       "1", ",",  " ",  "[",   "]",   "{",        "}",
                                       ":", "\"", "\\", "tru", "-0",  "E5"};
  for (int k = 0; k < 600; ++k) {
    std::string v = values[static_cast<size_t>(k) % 400];
    for (int e = 1 + static_cast<int>(rng() % 3); e > 0; --e) {
      const size_t at = rng() % (v.size() + 1);
      if (rng() % 3 == 0 && at < v.size())
        v.erase(at, 1);
      else
        v.insert(at, edits[rng() % edits.size()]);
    }
    values.push_back(v);
  }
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
  // Lone surrogates, which json.loads keeps and pythonJsonLoads reads as U+FFFD: alone, in keys,
  // lists and dicts (repr), next to pairs.
  for (const char* v : {R"("\ud800")", R"("plan \uDC00 end")", R"(["\ud83d", "\ud83d\ude00", 1])",
                        R"({"\udbff": "\udfff\ud800", "k": ["\ude00\ud83d"]})",
                        R"({"\ud800": 1, "\udbff": 2})", R"(["\ud800\ud83d\ude00", "\\ud800"])"})
    values.push_back(v);
  smartway::testing::TempDir dir;
  std::string lines;
  for (const auto& v : values) lines += v + "\n";
  smartway::testing::writeText(dir / "values.jsonl", lines);
  auto reference = runStrReference((dir / "values.jsonl").string());
  ASSERT_TRUE(reference.failure.empty()) << reference.failure;
  if (!reference.skip.empty()) GTEST_SKIP() << reference.skip;
  std::istringstream& want = reference.lines;
  int compared = 0, refused = 0, lone_surrogates = 0;
  for (const auto& v : values) {
    std::string line;
    ASSERT_TRUE(std::getline(want, line)) << "python printed fewer lines than values";
    const auto python = nlohmann::json::parse(line);
    if (python.is_null()) {
      EXPECT_THROW(pythonStrOfJson(v), core::InputError) << v;
      ++refused;
    } else {
      EXPECT_EQ(pythonStrOfJson(v), python.get<std::string>()) << v;
      lone_surrogates += core::withLoneSurrogatesReplaced(v) != v;
    }
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(values.size()));
  EXPECT_GT(refused, 300);        // the edits reach the refusals
  EXPECT_GE(lone_surrogates, 6);  // compared as Python's value with U+FFFD in their place
}

std::string utf8(uint32_t cp) {
  std::string out;
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
  return out;
}

// repr() of every code point from U+0080 up (surrogates aside, which UTF-8 cannot hold), 256 at a
// time, against Python itself: the table's escapes, \x / \u / \U, and the quotes.
TEST(PythonRepr, ReprOfEveryCodePointIsPythons) {
  auto reference = runStrReference("--every-code-point");
  ASSERT_TRUE(reference.failure.empty()) << reference.failure;
  if (!reference.skip.empty()) GTEST_SKIP() << reference.skip;
  std::istringstream& want = reference.lines;
  int chunks = 0, differing = 0;
  for (uint32_t start = 0x80; start < 0x110000; start += 256) {
    std::string text;
    for (uint32_t cp = start; cp < std::min<uint32_t>(start + 256, 0x110000); ++cp)
      if (cp < 0xd800 || cp > 0xdfff) text += utf8(cp);
    if (text.empty()) continue;
    std::string line;
    ASSERT_TRUE(std::getline(want, line)) << "python printed fewer lines than chunks";
    const std::string python_repr = nlohmann::json::parse(line).get<std::string>();
    if (pythonRepr(text) != python_repr && ++differing <= 3)
      ADD_FAILURE() << "repr differs from U+" << std::hex << start;
    ++chunks;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(chunks, 4345);  // 4352 strings of 256 from U+0080, less the 7 of surrogates only
}

// The committed table is what its script writes with this Python (no hand edits).
TEST(PythonRepr, TheTableIsWhatItsScriptWrites) {
  smartway::testing::TempDir dir;
  const auto out = dir / "table.inc";
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/gen_python_nonprintable.py " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string written = core::readFile(out);
  if (written.find("\"" + std::string(pythonReprUnicodeVersion()) + "\"") == std::string::npos)
    GTEST_SKIP() << "this Python's Unicode is not the table's: " << r.output;
  EXPECT_EQ(written, core::readFile("lib/mllm/python_nonprintable.inc"))
      << "rerun scripts/gen_python_nonprintable.py";
}

}  // namespace
}  // namespace smartway::mllm
