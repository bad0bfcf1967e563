#include "core/json_io.h"

#include <gtest/gtest.h>

#include <limits>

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
  smartway::testing::writeText(dir / "x.json.gz", "\x1f\x8b\x08\x00garbage-not-deflate");
  EXPECT_THROW(readJson(dir / "x.json.gz"), InputError);
}

TEST(JsonIo, ANumberOutOfRangeIsAnInputError) {  // found by tests/fuzz/episodes_fuzz.cpp
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "big.json", "{\"x\": 10.45E832092285}");
  EXPECT_THROW(readJson(dir / "big.json"), InputError);
}

}  // namespace
}  // namespace smartway::core
