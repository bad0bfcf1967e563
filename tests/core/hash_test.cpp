#include "core/hash.h"

#include <gtest/gtest.h>

namespace smartway::core {
namespace {

TEST(Hash, MatchesPublishedFnv1a64Vectors) {
  EXPECT_EQ(Fnv1a64().value(), 0xcbf29ce484222325ull);  // the offset basis (empty input)
  EXPECT_EQ(Fnv1a64().add("a").value(), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64().add("foobar").value(), 0x85944171f73967e8ull);
  EXPECT_EQ(Fnv1a64().add("foobar").hex(), "85944171f73967e8");
}

TEST(Hash, ChunkedInputHashesLikeOneBuffer) {
  EXPECT_EQ(Fnv1a64().add("foo").add("bar").value(), Fnv1a64().add("foobar").value());
  EXPECT_NE(Fnv1a64().add("foobar").value(), Fnv1a64().add("foobaz").value());
}

// Over words: every byte counts, the tail past the last whole word too.
TEST(Hash, WordsSeeEveryByte) {
  std::string bytes(21, 'x');  // two words and a 5-byte tail
  const auto base = Fnv1a64().addWords(bytes.data(), bytes.size()).value();
  EXPECT_EQ(Fnv1a64().addWords(bytes.data(), bytes.size()).value(), base);
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto changed = bytes;
    changed[i] ^= 0x40;
    EXPECT_NE(Fnv1a64().addWords(changed.data(), changed.size()).value(), base) << i;
  }
  EXPECT_EQ(Fnv1a64().addWords("abc", 3).value(), Fnv1a64().add("abc").value());  // tail only
}

}  // namespace
}  // namespace smartway::core
