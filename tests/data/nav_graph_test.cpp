#include "data/nav_graph.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "sim/fixtures.h"
#include "sim/navmesh.h"
#include "testing/support.h"

namespace smartway::data {
namespace {

TEST(NavGraph, BuiltEdgesAreShortVisibleAndSpaced) {
  const sim::NavMesh nav = sim::NavMesh::build(sim::fixtures::wallScene());
  std::mt19937_64 rng(4);
  const NavGraph g = buildNavGraph(nav, "walls", {}, rng);
  ASSERT_GE(g.nodeCount(), 10);
  for (int a = 0; a < g.nodeCount(); ++a)
    for (int b = a + 1; b < g.nodeCount(); ++b)
      EXPECT_GE((g.positions[a] - g.positions[b]).horizontalNorm(), 2.0f - 1e-4f);
  ASSERT_FALSE(g.edges.empty());
  for (const auto& [a, b] : g.edges) {
    EXPECT_LE((g.positions[a] - g.positions[b]).horizontalNorm(), 3.25f);
    EXPECT_TRUE(nav.visible(g.positions[a], g.positions[b]));
    // No edge crosses the wall (z = 0 between x = -5 and 3).
    const Vec3 &p = g.positions[a], &q = g.positions[b];
    if ((p.z > 0) != (q.z > 0)) {
      const float t = p.z / (p.z - q.z), x = p.x + t * (q.x - p.x);
      EXPECT_GT(x, 3.0f);
    }
  }
  std::mt19937_64 again(4);
  EXPECT_EQ(buildNavGraph(nav, "walls", {}, again).positions, g.positions);
}

TEST(NavGraph, HabitatJsonRoundTrip) {
  smartway::testing::TempDir dir;
  NavGraph g;
  g.scan = "scanA";
  g.ids = {"n0", "n1", "n2"};
  g.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 2}};
  g.edges = {{0, 1}, {1, 2}};
  writeNavGraphs(dir / "g.json", {g});
  const auto back = readNavGraphs(dir / "g.json");
  ASSERT_EQ(back.count("scanA"), 1u);
  const NavGraph& r = back.at("scanA");
  EXPECT_EQ(r.nodeCount(), 3);
  EXPECT_EQ(r.edges.size(), 2u);
  EXPECT_EQ(r.adjacency()[1].size(), 2u);
}

TEST(NavGraph, MalformedJsonIsInputError) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "a.json", R"({"s": {"nodes": {"a": [0, 1]}}})");
  EXPECT_THROW(readNavGraphs(dir / "a.json"), core::InputError);
  smartway::testing::writeText(
      dir / "b.json",
      R"({"s": {"nodes": {"a": [0, 1, 2]}, "edges": {"0": {"nodes": ["a", "zz"]}}}})");
  EXPECT_THROW(readNavGraphs(dir / "b.json"), core::InputError);
  smartway::testing::writeText(dir / "c.json", "[1, 2]");
  EXPECT_THROW(readNavGraphs(dir / "c.json"), core::InputError);
  // Each of these once escaped as a JSON type error or a non-finite position.
  for (const char* text :
       {R"({"s": 5})", R"({"s": {"nodes": {"a": [0, 1, 1e300]}}})",
        R"({"s": {"nodes": {"a": [0, 1, 2]}, "edges": {"0": {"nodes": [1, 2]}}}})",
        R"({"s": {"nodes": {"a": [0, 1, 2]}, "edges": [["a", "a"]]}})",
        R"({"s": {"nodes": {"a": [0, 1, 2]}, "edges": {"0": ["a", "a"]}}})"}) {
    smartway::testing::writeText(dir / "d.json", text);
    EXPECT_THROW(readNavGraphs(dir / "d.json"), core::InputError) << text;
  }
}

}  // namespace
}  // namespace smartway::data
