#include "sim/navmesh.h"

#include <DetourAlloc.h>
#include <DetourNavMesh.h>
#include <DetourNavMeshBuilder.h>
#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <random>
#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "sim/fixtures.h"
#include "sim/house_generator.h"
#include "testing/support.h"

namespace smartway::sim {
namespace {

TEST(NavMesh, OpenFloorGeodesicIsEuclidean) {
  const NavMesh nav = NavMesh::build(fixtures::floorScene(10.f));
  EXPECT_EQ(nav.islandCount(), 1);
  const Vec3 a{-3.f, 0.f, -2.f}, b{2.f, 0.f, 3.f};
  const auto sa = nav.snap(a), sb = nav.snap(b);
  ASSERT_TRUE(sa && sb);
  EXPECT_NEAR(nav.geodesicDistance(a, b), (*sb - *sa).norm(), 1e-3);
  EXPECT_TRUE(nav.visible(a, b));
  // Area: 10 x 10 less the erosion on each side, 0.1 m radius plus Recast's border voxel.
  EXPECT_NEAR(nav.area(), 9.7 * 9.7, 1.0);
}

TEST(NavMesh, WallMakesGeodesicLongerThanEuclidean) {
  const NavMesh nav = NavMesh::build(fixtures::wallScene());
  const Vec3 a{-2.f, 0.f, -2.f}, b{-2.f, 0.f, 2.f};  // either side of the wall
  const double euclid = 4.0, geo = nav.geodesicDistance(a, b);
  // Around the wall end at x = 3 (+ radius): at least 2 * hypot(5.1, 2).
  EXPECT_GT(geo, 2 * std::hypot(5.1, 2.0) - 0.2);
  EXPECT_GT(geo, euclid + 5);
  EXPECT_FALSE(nav.visible(a, b));
  const auto path = nav.shortestPath(a, b);
  ASSERT_GE(path.size(), 3u);
  for (const auto& p : path) EXPECT_GT(p.x, -2.1f);
  bool rounds_the_end = false;
  for (const auto& p : path) rounds_the_end = rounds_the_end || p.x > 3.f;
  EXPECT_TRUE(rounds_the_end);
}

TEST(NavMesh, SimpleRoomPathsGoAroundBoxAndTable) {
  SMARTWAY_REQUIRE_SHARED(file, "scenes/habitat_test_assets/simple_room.glb");
  const Scene scene = loadScene(file, {UpAxis::Z, 1.0});
  const NavMesh nav = NavMesh::build(scene);
  // Slab 10.5 x 10.9 eroded by 0.1 m, minus the 2 m box and the 1.4 m table (+ radius each):
  // about 110.2 - 4.8 - 2.6 = 102.8 m^2 on the main island; the box top is an island of its own.
  EXPECT_NEAR(nav.area(), 102.8, 4.0);
  EXPECT_GE(nav.islandCount(), 2);
  // Find the box (2 x 2 x 2) and the table top from the geometry: the two obstacles.
  const Bounds3 b = nav.bounds();
  const float floor_y = nav.snap(b.center() + Vec3{3.f, 0.f, 3.f})->y;
  EXPECT_NEAR(floor_y, 0.146f, 0.2f);  // navmesh heights sit up to ~0.19 m above the floor
  // Probe a line of straight crossings: some must detour (an obstacle in between).
  int detours = 0, straight = 0;
  for (float z = b.min.z + 0.5f; z < b.max.z - 0.5f; z += 0.25f) {
    const Vec3 from{b.min.x + 0.3f, floor_y, z}, to{b.max.x - 0.3f, floor_y, z};
    if (!nav.isNavigable(*nav.snap(from)) || !nav.isNavigable(*nav.snap(to))) continue;
    const double geo = nav.geodesicDistance(from, to);
    const double euclid = (*nav.snap(to) - *nav.snap(from)).horizontalNorm();
    if (geo > euclid + 0.05) {
      ++detours;
      EXPECT_FALSE(nav.visible(from, to));
    } else {
      ++straight;
    }
  }
  EXPECT_GE(detours, 8);   // rows crossing the box or the table (>= 2 m of rows)
  EXPECT_GE(straight, 8);  // rows passing neither
}

TEST(NavMesh, SaveLoadRoundTrip) {
  smartway::testing::TempDir dir;
  const NavMesh nav = NavMesh::build(fixtures::wallScene());
  nav.save(dir / "w.navmesh");
  const NavMesh loaded = NavMesh::load(dir / "w.navmesh");
  EXPECT_EQ(loaded.polygonCount(), nav.polygonCount());
  EXPECT_DOUBLE_EQ(loaded.area(), nav.area());
  const Vec3 a{-2.f, 0.f, -2.f}, b{-2.f, 0.f, 2.f};
  EXPECT_DOUBLE_EQ(loaded.geodesicDistance(a, b), nav.geodesicDistance(a, b));
  EXPECT_DOUBLE_EQ(loaded.config().agent_radius, 0.1);
}

TEST(NavMesh, CorruptCacheIsInputError) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "bad.navmesh", "SWNM garbage");
  EXPECT_THROW(NavMesh::load(dir / "bad.navmesh"), core::InputError);
  smartway::testing::writeText(dir / "other.navmesh", "not a navmesh at all");
  EXPECT_THROW(NavMesh::load(dir / "other.navmesh"), core::InputError);
  EXPECT_THROW(NavMesh::load(dir / "missing.navmesh"), core::InputError);
  // A truncated real cache.
  NavMesh::build(fixtures::floorScene()).save(dir / "ok.navmesh");
  const std::string bytes = core::readFile(dir / "ok.navmesh");
  smartway::testing::writeText(dir / "cut.navmesh", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(NavMesh::load(dir / "cut.navmesh"), core::InputError);
}

// A long run reads each scene's navmesh file before its first scene: an absent file (built
// later) passes, a corrupt one names the scene, the file and both ways out.
TEST(NavMesh, ACheckedNavmeshFileNamesItsSceneWhenCorrupt) {
  smartway::testing::TempDir dir;
  EXPECT_NO_THROW(checkNavMeshFile(dir / "absent.navmesh", "absent"));
  NavMesh::build(fixtures::floorScene()).save(dir / "ok.navmesh");
  EXPECT_NO_THROW(checkNavMeshFile(dir / "ok.navmesh", "ok"));
  const std::string bytes = core::readFile(dir / "ok.navmesh");
  smartway::testing::writeText(dir / "cut.navmesh", bytes.substr(0, bytes.size() - 8));
  try {
    checkNavMeshFile(dir / "cut.navmesh", "house_7");
    FAIL();
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scene house_7"), std::string::npos) << what;
    EXPECT_NE(what.find((dir / "cut.navmesh").string()), std::string::npos) << what;
    EXPECT_NE(what.find("move it away"), std::string::npos) << what;
  }
}

// Detour follows the tile's counts and indices without bounds checks, so a cache from elsewhere
// is checked first: each corruption below would make it read outside the tile.
TEST(NavMesh, CorruptTileDataIsRefusedBeforeDetourReadsIt) {
  smartway::testing::TempDir dir;
  NavMesh::build(fixtures::wallScene()).save(dir / "ok.navmesh");
  const std::string good = core::readFile(dir / "ok.navmesh");
  const size_t tile =
      4 + 4 + 4 + 13 * sizeof(double) + 4;  // magic, version, config block, data size
  dtMeshHeader h;
  std::memcpy(&h, good.data() + tile, sizeof h);
  ASSERT_EQ(h.magic, DT_NAVMESH_MAGIC);
  ASSERT_GT(h.bvNodeCount, 0);
  const size_t polys =
      tile + 4 * ((sizeof(dtMeshHeader) + 3) / 4) + 4 * ((12 * size_t(h.vertCount) + 3) / 4);
  const size_t nodes = good.size() - sizeof(dtBVNode) * size_t(h.bvNodeCount);
  const auto corrupt = [&](const std::string& name, size_t at, const void* value, size_t n,
                           const std::string& expected) {
    std::string bytes = good;
    std::memcpy(bytes.data() + at, value, n);
    smartway::testing::writeText(dir / name, bytes);
    try {
      NavMesh::load(dir / name);
      ADD_FAILURE() << name << " loaded";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  const int more_polys = h.polyCount + 1000, more_verts = h.vertCount + 1;
  corrupt("polys.navmesh", tile + offsetof(dtMeshHeader, polyCount), &more_polys, 4,
          "polygon and detail mesh counts disagree");
  corrupt("verts.navmesh", tile + offsetof(dtMeshHeader, vertCount), &more_verts, 4,
          "counts describe");
  const unsigned short far_vertex = 0xfff0;
  corrupt("vertex.navmesh", polys + offsetof(dtPoly, verts), &far_vertex, 2,
          "names a vertex or neighbour");
  const int far_poly = h.polyCount + 5;
  corrupt("node.navmesh", nodes + offsetof(dtBVNode, i), &far_poly, 4, "bounding-volume node 0");
  // What the navmesh fuzzer found crashing Detour's queries (a null edge in its closest-point
  // search), hanging them (a raycast going round a broken adjacency) or a NaN build setting (UB
  // casting it), each refused at load; and the fuzzer's seeds, a generated house in our format
  // and in habitat-sim's two, and the hand-written tile without a bounding-volume tree of
  // AStepStoppedOnAnEdgeSharedWithAnotherIslandEndsOnItsOwn, still load.
  for (const char* seed : {"house.navmesh", "house_habitat_v1.navmesh", "house_habitat_v2.navmesh",
                           "touching_islands_no_bvtree.navmesh"})
    EXPECT_GT(NavMesh::load(smartway::testing::fuzzCorpus("navmesh") / seed).polygonCount(), 0)
        << seed;
  for (const char* found : {"detour_null_edge_1", "detour_null_edge_2", "detour_null_boundary_edge",
                            "detour_raycast_loop", "nan_build_setting"})
    EXPECT_THROW(NavMesh::load(smartway::testing::fuzzCorpus("navmesh") / found), core::InputError)
        << found;
}

// habitat-sim's own .navmesh file (MP3D's download keeps one beside each scan), written from a
// navmesh of ours by tests/sim/data/habitat_navmesh.py, a transcription of habitat-sim's layout.
std::filesystem::path habitatNavmesh(const std::filesystem::path& ours,
                                     const std::filesystem::path& out,
                                     const std::string& options = "") {
  const auto r = smartway::testing::runCommand(smartway::testing::python() +
                                               " tests/sim/data/habitat_navmesh.py " +
                                               ours.string() + " " + out.string() + " " + options);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return out;
}

TEST(NavMesh, HabitatSimNavmeshFilesLoadAsTheNavmeshTheyHold) {
  smartway::testing::TempDir dir;
  NavMeshConfig wide;
  wide.agent_radius = 0.25;  // not the default: the file's settings must win
  const NavMesh nav = NavMesh::build(fixtures::wallScene(), wide);
  nav.save(dir / "ours.navmesh");
  const Vec3 a{-2.f, 0.f, -2.f}, b{-2.f, 0.f, 2.f}, wall{0.f, 0.f, 0.f};
  for (const int version : {1, 2}) {
    SCOPED_TRACE(version);
    const NavMesh habitat = NavMesh::load(
        habitatNavmesh(dir / "ours.navmesh", dir / ("v" + std::to_string(version) + ".navmesh"),
                       "--version " + std::to_string(version)));
    EXPECT_EQ(habitat.polygonCount(), nav.polygonCount());
    EXPECT_EQ(habitat.islandCount(), nav.islandCount());
    EXPECT_DOUBLE_EQ(habitat.area(), nav.area());
    EXPECT_DOUBLE_EQ(habitat.geodesicDistance(a, b), nav.geodesicDistance(a, b));
    const StepResult step = habitat.tryStep(a, wall), want = nav.tryStep(a, wall);
    EXPECT_EQ(step.position, want.position);
    EXPECT_EQ(step.collided, want.collided);
    // Version 2 keeps every build setting; version 1 only what the tile header holds.
    EXPECT_FLOAT_EQ(habitat.config().agent_radius, 0.25f);
    EXPECT_FLOAT_EQ(habitat.config().cell_size, 0.05f);
    EXPECT_FLOAT_EQ(habitat.config().agent_height, 1.5f);
  }
}

// A scene's navmesh is the file beside its mesh when there is one, else built, nothing written.
TEST(NavMesh, SceneNavmeshIsTheFileBesideTheMeshElseBuilt) {
  smartway::testing::TempDir dir;
  const Scene scene = fixtures::wallScene();
  NavMeshConfig wide;
  wide.agent_radius = 0.3;
  NavMesh::build(scene, wide).save(dir / "ours.navmesh");
  const auto mesh = dir / "house.glb";  // only its name is used
  EXPECT_EQ(navMeshFileOf(mesh), dir / "house.navmesh");
  EXPECT_DOUBLE_EQ(sceneNavMesh(scene, mesh, {}).area(), NavMesh::build(scene).area());
  EXPECT_FALSE(std::filesystem::exists(dir / "house.navmesh"));
  habitatNavmesh(dir / "ours.navmesh", dir / "house.navmesh");
  EXPECT_DOUBLE_EQ(sceneNavMesh(scene, mesh, {}).area(), NavMesh::build(scene, wide).area());
}

TEST(NavMesh, MalformedHabitatSimNavmeshIsInputErrorNamingWhy) {
  smartway::testing::TempDir dir;
  NavMesh::build(fixtures::floorScene()).save(dir / "ours.navmesh");
  const auto why = [&](const std::string& options) {
    const auto path = habitatNavmesh(dir / "ours.navmesh", dir / "bad.navmesh", options);
    return smartway::testing::messageOf<core::InputError>([&] { NavMesh::load(path); });
  };
  EXPECT_NE(why("--tiles 4").find("4 tiles"), std::string::npos);
  EXPECT_NE(why("--version 3").find("version 3"), std::string::npos);
  EXPECT_NE(why("--trailing 8").find("data size does not match"), std::string::npos);
  const std::string good = core::readFile(habitatNavmesh(dir / "ours.navmesh", dir / "v1.navmesh"));
  smartway::testing::writeText(dir / "cut.navmesh", good.substr(0, 30));
  EXPECT_NE(smartway::testing::messageOf<core::InputError>([&] {
              NavMesh::load(dir / "cut.navmesh");
            }).find("truncated"),
            std::string::npos);
}

// habitat-sim's removeZeroAreaPolys: a polygon whose detail triangles cover (nearly) nothing is
// not walkable. Every vertex of a real tile moved onto one point leaves nothing to stand on.
TEST(NavMesh, ZeroAreaPolygonsAreNotWalkable) {
  smartway::testing::TempDir dir;
  const NavMesh nav = NavMesh::build(fixtures::floorScene());
  nav.save(dir / "ok.navmesh");
  std::string bytes = core::readFile(dir / "ok.navmesh");
  const size_t tile = 4 + 4 + 4 + 13 * sizeof(double) + 4;
  dtMeshHeader h;
  std::memcpy(&h, bytes.data() + tile, sizeof h);
  const auto align4 = [](size_t n) { return (n + 3) / 4 * 4; };
  const size_t verts = tile + align4(sizeof(dtMeshHeader));
  const size_t detail_verts =
      verts + align4(12 * size_t(h.vertCount)) + align4(sizeof(dtPoly) * h.polyCount) +
      align4(sizeof(dtLink) * h.maxLinkCount) + align4(sizeof(dtPolyDetail) * h.detailMeshCount);
  for (const auto& [at, count] : {std::pair{verts, h.vertCount}, {detail_verts, h.detailVertCount}})
    for (int v = 0; v < count; ++v) std::memcpy(bytes.data() + at + 12 * size_t(v), h.bmin, 12);
  smartway::testing::writeText(dir / "flat.navmesh", bytes);
  const NavMesh flat = NavMesh::load(dir / "flat.navmesh");
  EXPECT_EQ(flat.polygonCount(), nav.polygonCount());
  EXPECT_EQ(flat.islandCount(), 0);
  EXPECT_EQ(flat.area(false), 0.0);
  EXPECT_FALSE(flat.snap({h.bmin[0], h.bmin[1], h.bmin[2]}));
  EXPECT_TRUE(nav.snap(nav.bounds().center()));
}

// Two islands that touch: a 0.1 m strip (polygon 0) between two rooms joined above it (1-5),
// sharing its edges with them unlinked, as an infinitely thin wall would leave them. Recast never
// makes these from a mesh, so the tile is written by hand (Detour units: 5 cm cells, y = 0).
std::string touchingIslandsTile() {
  // x at 0, 1.0, 1.1, 3.0 m; z at 0, 1, 2 m: vertex 4 * row + column.
  std::vector<unsigned short> verts;
  for (const unsigned short z : {0, 20, 40})
    for (const unsigned short x : {0, 20, 22, 60}) verts.insert(verts.end(), {x, 0, z});
  constexpr unsigned short kWall = 0xffff;
  // Per polygon 4 vertices (clockwise seen from above, as Recast's) then, per edge (vertex k to
  // k + 1), the polygon across or a wall.
  const std::vector<unsigned short> polys{
      5,  6,  2, 1, kWall, kWall, kWall, kWall,  // 0: the strip, x 1.0-1.1, z 0-1
      4,  5,  1, 0, 3,     kWall, kWall, kWall,  // 1: left room
      6,  7,  3, 2, 5,     kWall, kWall, kWall,  // 2: right room
      8,  9,  5, 4, kWall, 4,     1,     kWall,  // 3-5: the joining row, z 1-2
      9,  10, 6, 5, kWall, 5,     kWall, 3,      //
      10, 11, 7, 6, kWall, kWall, 2,     4};
  std::vector<unsigned short> flags(6, 1);
  std::vector<unsigned char> areas(6, 63);
  dtNavMeshCreateParams p{};
  p.verts = verts.data();
  p.vertCount = static_cast<int>(verts.size() / 3);
  p.polys = polys.data();
  p.polyFlags = flags.data();
  p.polyAreas = areas.data();
  p.polyCount = 6;
  p.nvp = 4;
  p.walkableHeight = 1.5f;
  p.walkableRadius = 0.1f;
  p.walkableClimb = 0.2f;
  p.cs = 0.05f;
  p.ch = 0.2f;
  p.bmax[0] = 3.f;
  p.bmax[1] = 1.f;
  p.bmax[2] = 2.f;
  p.buildBvTree = false;  // Detour then searches in polygon order: on a shared edge, the strip
  unsigned char* data = nullptr;
  int size = 0;
  EXPECT_TRUE(dtCreateNavMeshData(&p, &data, &size));  // no detail mesh: Detour fans the polygons
  std::string tile(reinterpret_cast<const char*>(data), static_cast<size_t>(size));
  dtFree(data);
  return tile;
}

// habitat-sim's tryStep nudge: a step that stops on the edge the start's island shares with
// another island ends 0.1 mm inside the polygon it reached, so the agent never stands on a
// point whose nearest polygon is another island's.
TEST(NavMesh, AStepStoppedOnAnEdgeSharedWithAnotherIslandEndsOnItsOwn) {
  smartway::testing::TempDir dir;
  NavMesh::build(fixtures::floorScene()).save(dir / "floor.navmesh");
  std::string cache = core::readFile(dir / "floor.navmesh");
  const size_t size_at = 4 + 4 + 4 + 13 * sizeof(double);  // our cache's header, then the tile
  const std::string tile = touchingIslandsTile();
  const auto tile_size = static_cast<uint32_t>(tile.size());
  cache.replace(size_at, std::string::npos,
                std::string(reinterpret_cast<const char*>(&tile_size), 4));
  smartway::testing::writeText(dir / "touching.navmesh", cache + tile);
  const NavMesh nav = NavMesh::load(dir / "touching.navmesh");
  ASSERT_EQ(nav.islandCount(), 2);
  const Vec3 start{0.95f, 0.f, 0.5f}, end{1.2f, 0.f, 0.5f}, edge{1.f, 0.f, 0.5f};
  const int rooms = nav.islandOf(start);
  ASSERT_EQ(nav.islandOf(end), rooms);  // the step's end is the start's island: it is taken
  ASSERT_NE(nav.islandOf({1.05f, 0.f, 0.5f}), rooms);
  ASSERT_NE(nav.islandOf(edge), rooms);  // the edge's nearest polygon is the strip's
  // Around the strip through the joining row (corners at x 1.0 and 1.1, z 1).
  EXPECT_NEAR(nav.geodesicDistance(start, end), std::hypot(0.05, 0.5) + 0.1 + std::hypot(0.1, 0.5),
              1e-3);
  const StepResult step = nav.tryStep(start, end);
  EXPECT_TRUE(step.collided);
  EXPECT_EQ(nav.islandOf(step.position), rooms);
  EXPECT_NEAR(step.position.x, 1.f - 1e-4f, 2e-5f);  // towards the left room's centre (0.5, 0.5)
  EXPECT_NEAR(step.position.z, 0.5f, 2e-5f);
}

TEST(NavMesh, SceneWithoutNavigableAreaIsInputError) {
  Scene s;
  fixtures::addBoxObject(s, "wall_0", {0.f, 0.f, 0.f}, {0.05f, 3.f, 5.f});  // too thin to stand on
  EXPECT_THROW(NavMesh::build(s), core::InputError);
}

TEST(NavMesh, SlidingAlongAWallMovesAndCollides) {
  const NavMesh nav = NavMesh::build(fixtures::wallScene());
  const Vec3 start = *nav.snap({-2.f, 0.f, 0.5f});
  // 45 deg into the wall (towards -z and +x): slides along +x.
  const Vec3 end = start + Vec3{0.25f, 0.f, -0.25f} * 1.4142f;
  const StepResult slide = nav.tryStep(start, end, true);
  EXPECT_TRUE(slide.collided);
  EXPECT_GT(slide.position.x - start.x, 0.1f);       // it moved along the wall
  EXPECT_GT(slide.position.z, 0.1f + 0.1f - 0.02f);  // but not through it (face + radius)
  // Without sliding the agent stops where the segment meets the eroded wall edge.
  const StepResult stop = nav.tryStep(start, end, false);
  EXPECT_TRUE(stop.collided);
  EXPECT_LT(stop.position.x - start.x, slide.position.x - start.x);
  EXPECT_NEAR(stop.position.x - start.x, start.z - stop.position.z,
              0.02f);  // stayed on the 45 deg line
  // A free step is exact and not a collision.
  const StepResult free_step = nav.tryStep(start, start + Vec3{0.f, 0.f, 0.25f}, true);
  EXPECT_FALSE(free_step.collided);
  EXPECT_NEAR(free_step.position.z - start.z, 0.25f, 1e-4);
}

// habitat-sim's tryStep: a step whose end lies nearest a polygon of another island (here the top
// of a 0.4 m platform, an island of its own) goes nowhere and collides; it does not slide.
TEST(NavMesh, AStepEndingNearestAnotherIslandStaysPut) {
  Scene scene = fixtures::floorScene(10.f);
  fixtures::addBoxObject(scene, "bed_0", {0.f, 0.f, -1.f}, {2.f, 0.4f, 1.f});
  const NavMesh nav = NavMesh::build(scene);
  ASSERT_EQ(nav.islandCount(), 2);
  const Vec3 start = *nav.snap({-0.2f, 0.f, 0.f});  // on the floor, at the platform's eroded edge
  const Vec3 onto_platform = start + Vec3{0.5f, 0.f, 0.f};
  ASSERT_NE(nav.islandOf(onto_platform), nav.islandOf(start));
  for (const bool sliding : {true, false}) {
    const StepResult step = nav.tryStep(start, onto_platform, sliding);
    EXPECT_TRUE(step.collided);
    EXPECT_EQ(step.position, start) << "sliding " << sliding;
  }
  // Along the platform's side the end stays nearest the floor: the step is free.
  const StepResult along = nav.tryStep(start, start + Vec3{0.f, 0.f, 0.25f});
  EXPECT_FALSE(along.collided);
}

TEST(NavMesh, RandomPointsAreReproducibleAndOnTheMainIsland) {
  SMARTWAY_REQUIRE_SHARED(file, "scenes/habitat_test_assets/simple_room.glb");
  const NavMesh nav = NavMesh::build(loadScene(file, {UpAxis::Z, 1.0}));
  std::mt19937_64 r1(5), r2(5);
  for (int i = 0; i < 50; ++i) {
    const Vec3 p = nav.randomPoint(r1), q = nav.randomPoint(r2);
    EXPECT_EQ(p, q);
    EXPECT_EQ(nav.islandOf(p), nav.mainIsland());
    EXPECT_TRUE(nav.isNavigable(p));
    EXPECT_LT(p.y, 0.5f);  // never on the box or the table
  }
}

TEST(NavMesh, OffMeshPointsAreNotNavigable) {
  const NavMesh nav = NavMesh::build(fixtures::floorScene(4.f));
  EXPECT_FALSE(nav.isNavigable({0.f, 3.f, 0.f}));
  EXPECT_FALSE(nav.snap({50.f, 0.f, 0.f}).has_value());
  EXPECT_EQ(nav.islandOf({50.f, 0.f, 0.f}), -1);
  EXPECT_TRUE(std::isinf(nav.geodesicDistance({0.f, 0.f, 0.f}, {50.f, 0.f, 0.f})));
}

TEST(NavMesh, ConcurrentQueriesMatchSerialResults) {
  HouseGeneratorConfig c;
  c.min_rooms = c.max_rooms = 5;
  const NavMesh nav = NavMesh::build(HouseGenerator(c).generate(3, "house").scene);
  std::mt19937_64 rng(1);
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (int i = 0; i < 200; ++i) pairs.push_back({nav.randomPoint(rng), nav.randomPoint(rng)});
  struct Answer {
    double geodesic;
    size_t path_points;
    bool visible;
    Vec3 step;
    bool collided;
  };
  auto ask = [&](size_t i) {
    const auto& [a, b] = pairs[i];
    const auto step = nav.tryStep(a, a + (b - a) * (0.5f / std::max(0.5f, (b - a).norm())));
    return Answer{nav.geodesicDistance(a, b), nav.shortestPath(a, b).size(), nav.visible(a, b),
                  step.position, step.collided};
  };
  std::vector<Answer> serial;
  for (size_t i = 0; i < pairs.size(); ++i) serial.push_back(ask(i));
  std::vector<Answer> parallel(pairs.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round)
        for (size_t i = t; i < pairs.size(); i += 4) parallel[i] = ask(i);
    });
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(parallel[i].geodesic, serial[i].geodesic) << i;
    EXPECT_EQ(parallel[i].path_points, serial[i].path_points) << i;
    EXPECT_EQ(parallel[i].visible, serial[i].visible) << i;
    EXPECT_EQ((parallel[i].step - serial[i].step).norm(), 0.f) << i;
    EXPECT_EQ(parallel[i].collided, serial[i].collided) << i;
  }
  // Random points: each thread's own generator, the same sequence as serially.
  std::vector<Vec3> a(20), b(20);
  std::thread t1([&] {
    std::mt19937_64 r(9);
    for (auto& p : a) p = nav.randomPoint(r);
  });
  std::thread t2([&] {
    std::mt19937_64 r(9);
    for (auto& p : b) p = nav.randomPoint(r);
  });
  t1.join();
  t2.join();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ((a[i] - b[i]).norm(), 0.f);
}

}  // namespace
}  // namespace smartway::sim
