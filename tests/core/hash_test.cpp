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

}  // namespace
}  // namespace smartway::core
