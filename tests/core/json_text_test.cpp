#include "core/json_text.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace smartway::core {
namespace {

struct SurrogateCase {
  const char* text;
  const char* want;
};
// Each as json.loads reads it: a pair combines only with the low escape right after the high one.
constexpr SurrogateCase kSurrogateCases[] = {
    {R"("\ud800")", R"("\ufffd")"},                          // a high one alone
    {R"("\uDC00")", R"("\ufffd")"},                          // a low one alone, upper-case hex
    {R"("a\ud83d\ude00b")", R"("a\ud83d\ude00b")"},          // a pair, kept
    {R"("\ude00\ud83d")", R"("\ufffd\ufffd")"},              // the wrong order: two lone ones
    {R"("\ud800\ud83d\ude00")", R"("\ufffd\ud83d\ude00")"},  // a lone high, then a pair
    {R"("\ud800\u0041")", R"("\ufffd\u0041")"},              // a high one before another escape
    {R"("\\ud800")", R"("\\ud800")"},                        // an escaped backslash, then text
    {R"({"\udbff": ["\udfff", 1]})", R"({"\ufffd": ["\ufffd", 1]})"},  // keys and arrays too
    {R"("\u12" "\ud8")", R"("\u12" "\ud8")"},  // malformed: left for the parser
    {R"(\ud800)", R"(\ud800)"},                // outside a string: left as it is
    {R"("\"\ud800")", R"("\"\ufffd")"},        // after an escaped quote
    {R"("\ud800)", R"("\ufffd)"},              // a string the text cuts short
    {R"("no escapes")", R"("no escapes")"},
};

TEST(JsonText, LoneSurrogateEscapesBecomeReplacementCharacters) {
  for (const auto& c : kSurrogateCases)
    EXPECT_EQ(withLoneSurrogatesReplaced(c.text), c.want) << c.text;
}

TEST(JsonText, WhatJsonLoadsReadsNlohmannReads) {
  for (const char* text : {R"({"Thought": "\ud83d", "Action": "B"})", R"(["\udc00\ud800"])"}) {
    EXPECT_TRUE(nlohmann::json::parse(text, nullptr, false).is_discarded()) << text;
    const auto j = nlohmann::json::parse(withLoneSurrogatesReplaced(text), nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << text;
    EXPECT_NE(j.dump().find("\xEF\xBF\xBD"), std::string::npos) << "U+FFFD in UTF-8";
  }
}

}  // namespace
}  // namespace smartway::core
