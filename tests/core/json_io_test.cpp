#include "core/json_io.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::core {
namespace {

TEST(JsonIo, IntsOutsideIntsRangeAreInputErrors) {
  using nlohmann::json;
  EXPECT_EQ(intFromJson(json(7), "n"), 7);
  EXPECT_EQ(intFromJson(json(-3), "n"), -3);
  EXPECT_EQ(intFromJson(json(3.7), "n"), 3);  // truncated, as get<int> does
  EXPECT_EQ(intFromJson(json(2147483647u), "n"), 2147483647);
  EXPECT_EQ(intFromJson(json(-2147483648.5), "n"), -2147483647 - 1);
  for (const json& bad :
       {json(6.66667e55), json(2147483648.0), json(-2147483649.0), json(int64_t{1} << 40),
        json(uint64_t{1} << 63), json(-std::numeric_limits<double>::infinity())})
    EXPECT_THROW(intFromJson(bad, "step"), InputError) << bad.dump();
  EXPECT_THROW(intFromJson(json("7"), "n"), nlohmann::json::type_error);  // as get<int>
}

TEST(JsonIo, RoundTrip) {
  smartway::testing::TempDir dir;
  writeJsonAtomic(dir / "m.json", {{"open_pct", 87.5}, {"n", 3}});
  const auto j = readJson(dir / "m.json");
  EXPECT_DOUBLE_EQ(j["open_pct"].get<double>(), 87.5);
}

TEST(JsonIo, InvalidJsonNamesTheFile) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "bad.json", "{\"a\": ");
  try {
    readJson(dir / "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

TEST(JsonIo, ReadsGzipEpisodes) {
  SMARTWAY_REQUIRE_SHARED(path, "r2r_ce/val_unseen/OpenNav_R2R-CE_100_bertidx.json.gz");
  const auto j = readJson(path);
  ASSERT_TRUE(j.contains("episodes"));
  EXPECT_EQ(j["episodes"].size(), 100u);
}

TEST(JsonIo, CorruptGzipIsInputError) {
  smartway::testing::TempDir dir;
  // A gzip header cut short, and a whole header followed by bytes that are not deflate data
  // (sized: the header holds a NUL).
  static constexpr char kBytes[] = "\x1f\x8b\x08\x00garbage-not-deflate";
  for (const size_t size : {size_t{3}, sizeof kBytes - 1}) {
    smartway::testing::writeText(dir / "x.json.gz", std::string(kBytes, size));
    try {
      readJson(dir / "x.json.gz");
      FAIL() << size << " bytes were read";
    } catch (const InputError& e) {  // zlib's refusal, not the JSON parser's
      EXPECT_NE(std::string(e.what()).find("corrupt gzip file"), std::string::npos) << e.what();
    }
  }
}

TEST(JsonIo, ANumberOutOfRangeIsAnInputError) {  // found by tests/fuzz/episodes_fuzz.cpp
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "big.json", "{\"x\": 10.45E832092285}");
  EXPECT_THROW(readJson(dir / "big.json"), InputError);
}

}  // namespace
}  // namespace smartway::core
