#include "sim/house_generator.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "core/config.h"
#include "sim/navmesh.h"
#include "testing/support.h"

namespace smartway::sim {
namespace {

TEST(HouseGenerator, SameSeedSameHouse) {
  const HouseGenerator gen;
  const House a = gen.generate(42, "h"), b = gen.generate(42, "h");
  EXPECT_EQ(a.sidecarJson(), b.sidecarJson());
  ASSERT_EQ(a.scene.vertices.size(), b.scene.vertices.size());
  for (size_t i = 0; i < a.scene.vertices.size(); ++i)
    ASSERT_EQ(a.scene.vertices[i], b.scene.vertices[i]);
  EXPECT_NE(a.sidecarJson(), gen.generate(43, "h").sidecarJson());
}

TEST(HouseGenerator, RoomsTypesAndFurniture) {
  const HouseGenerator gen;
  std::set<std::string> seen_types, seen_categories;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const House h = gen.generate(seed, "h");
    EXPECT_GE(h.rooms.size(), 3u) << "seed " << seed;
    EXPECT_LE(h.rooms.size(), 8u) << "seed " << seed;
    EXPECT_GE(h.doors.size(), h.rooms.size() - 1) << "a spanning tree needs rooms - 1 doors";
    for (const auto& r : h.rooms) seen_types.insert(r.type);
    for (const auto& o : h.objects) {
      seen_categories.insert(o.category);
      EXPECT_GT(categoryIdOf(o.category), 0) << o.category;
      if (o.category != "wall" && o.category != "ceiling") EXPECT_FALSE(o.room.empty()) << o.name;
    }
  }
  for (const auto& t : roomTypes()) EXPECT_TRUE(seen_types.count(t)) << t;
  for (const char* c : {"bed", "sofa", "fridge", "toilet", "table", "chair", "tv"})
    EXPECT_TRUE(seen_categories.count(c)) << c;
}

TEST(HouseGenerator, EveryRoomReachableFromEveryOther) {
  const HouseGenerator gen;
  for (uint64_t seed : {1u, 2u, 7u, 11u, 20u}) {
    const House h = gen.generate(seed, "h");
    const NavMesh nav = NavMesh::build(h.scene);
    for (const auto& r : h.rooms) {
      ASSERT_TRUE(nav.isNavigable(*nav.snap(r.navigable_point))) << r.name;
      EXPECT_EQ(nav.islandOf(r.navigable_point), nav.mainIsland())
          << "seed " << seed << " " << r.name;
    }
    for (size_t i = 1; i < h.rooms.size(); ++i) {
      const double g = nav.geodesicDistance(h.rooms[0].navigable_point, h.rooms[i].navigable_point);
      EXPECT_TRUE(std::isfinite(g))
          << "seed " << seed << ": " << h.rooms[0].name << " -> " << h.rooms[i].name;
    }
  }
}

TEST(HouseGenerator, SidecarDescribesRoomsAndObjects) {
  const House h = HouseGenerator().generate(5, "house_5");
  const auto j = nlohmann::json::parse(h.sidecarJson());
  EXPECT_EQ(j["name"], "house_5");
  EXPECT_EQ(j["rooms"].size(), h.rooms.size());
  EXPECT_EQ(j["objects"].size(), h.objects.size());
  EXPECT_EQ(j["objects"][0]["min"].size(), 3u);
}

TEST(HouseGenerator, ConfigBoundsAreChecked) {
  const auto cfg = core::Config::fromString("min_rooms: 5\nmax_rooms: 4\n", "houses.yaml");
  EXPECT_THROW(HouseGeneratorConfig::fromConfig(cfg.root()), core::ConfigError);
  const auto ok = core::Config::fromString("min_rooms: 4\nmax_rooms: 4\n");
  const House h = HouseGenerator(HouseGeneratorConfig::fromConfig(ok.root())).generate(1, "h");
  EXPECT_EQ(h.rooms.size(), 4u);
}

TEST(HouseGenerator, HouseFilesAreWrittenOnceWithTheNavmeshLast) {
  smartway::testing::TempDir dir;
  EXPECT_EQ(houseName(42), "house_000042");
  HouseGeneratorConfig c;
  c.min_rooms = c.max_rooms = 3;
  const House house = HouseGenerator(c).generate(42, houseName(42));
  EXPECT_FALSE(houseFilesComplete(dir.path(), house.name));
  writeHouseFiles(dir.path(), house, NavMesh::build(house.scene));
  EXPECT_TRUE(houseFilesComplete(dir.path(), house.name));
  for (const char* ext : {".glb", ".json", ".navmesh"})
    EXPECT_TRUE(std::filesystem::exists(dir / (house.name + ext))) << ext;
  EXPECT_EQ(NavMesh::load(dir / (house.name + ".navmesh")).polygonCount(),
            NavMesh::build(house.scene).polygonCount());
}

}  // namespace
}  // namespace smartway::sim
