#include "llm/response_cache.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::llm {
namespace {

TEST(ResponseCache, Sha256MatchesFips180Vectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(ResponseCache, StoresAndFindsAcrossReopen) {
  smartway::testing::TempDir dir;
  ChatReply reply{"Action: C", "stop", 1234, 56};
  {
    ResponseCache cache(dir / "sub" / "cache.sqlite");
    EXPECT_FALSE(cache.find("k1"));
    cache.store("k1", "gpt-4o", reply);
    EXPECT_EQ(cache.size(), 1);
  }
  ResponseCache cache(dir / "sub" / "cache.sqlite");
  const auto hit = cache.find("k1");
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->content, "Action: C");
  EXPECT_EQ(hit->prompt_tokens, 1234);
  EXPECT_EQ(hit->completion_tokens, 56);
  EXPECT_FALSE(cache.find("k2"));
}

TEST(ResponseCache, AFileThatIsNotACacheIsAClearInputError) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "junk.sqlite", std::string(4096, 'x'));
  try {
    ResponseCache cache(dir / "junk.sqlite");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.sqlite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smartway::llm
