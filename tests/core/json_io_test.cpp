#include "core/json_io.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::core {
namespace {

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
