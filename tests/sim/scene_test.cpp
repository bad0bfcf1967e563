#include "sim/scene.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "sim/glb_writer.h"
#include "sim/house_generator.h"
#include "testing/support.h"

namespace smartway::sim {
namespace {

TEST(Scene, SimpleRoomZUpConvertsToYUp) {
  SMARTWAY_REQUIRE_SHARED(path, "scenes/habitat_test_assets/simple_room.glb");
  const Scene scene = loadScene(path, {UpAxis::Z, 1.0});
  EXPECT_EQ(scene.triangleCount(), 84u);
  // The floor slab: its top is the most common vertex height at the slab's extent.
  const Bounds3 b = scene.bounds();
  EXPECT_NEAR(b.size().x, 10.5, 0.1);
  EXPECT_NEAR(b.size().z, 10.9, 0.1);
  int at_top = 0;
  for (const auto& v : scene.vertices) at_top += std::abs(v.y - 0.146f) < 0.005f;
  EXPECT_GE(at_top, 4) << "no vertices at the slab top y = 0.146";
  // Loaded Y-up without conversion, the slab would stand on its side: y spans ~10.9 m.
  const Scene raw = loadScene(path, {UpAxis::Y, 1.0});
  EXPECT_NEAR(raw.bounds().size().y, 10.9, 0.1);
}

TEST(Scene, CategoryIdsFromNames) {
  EXPECT_EQ(categoryNames()[categoryIdOf("chair_3")], "chair");
  EXPECT_EQ(categoryNames()[categoryIdOf("Sofa.001")], "sofa");
  EXPECT_EQ(categoryIdOf("spaceship"), 0);
  for (const char* s : {"floor", "wall", "ceiling", "unknown", ""})
    EXPECT_TRUE(isStructureCategory(s)) << s;
  for (const char* s : {"sofa", "door", "fridge"}) EXPECT_FALSE(isStructureCategory(s)) << s;
}

TEST(Scene, MissingFileIsInputError) {
  EXPECT_THROW(loadScene("/nonexistent/scene.glb"), core::InputError);
}

TEST(Scene, UnreadableFileIsInputError) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "broken.glb", "glTF this is not a real file");
  EXPECT_THROW(loadScene(dir / "broken.glb"), core::InputError);
}

TEST(Scene, BadUpAxisIsInputError) { EXPECT_THROW(parseUpAxis("x"), core::InputError); }

TEST(Scene, GlbRoundTripKeepsObjectsMaterialsAndTextures) {
  smartway::testing::TempDir dir;
  const House house = HouseGenerator().generate(3, "house_rt");
  writeGlb(dir / "house_rt.glb", house.scene);
  const Scene loaded = loadScene(dir / "house_rt.glb");
  EXPECT_EQ(loaded.triangleCount(), house.scene.triangleCount());
  EXPECT_EQ(loaded.objects.size(), house.scene.objects.size());
  EXPECT_EQ(loaded.textures.size(), house.scene.textures.size());
  ASSERT_FALSE(loaded.textures.empty());
  EXPECT_EQ(loaded.textures[0].width, 64);
  const Bounds3 a = house.scene.bounds(), b = loaded.bounds();
  EXPECT_NEAR(a.min.x, b.min.x, 1e-4);
  EXPECT_NEAR(a.max.y, b.max.y, 1e-4);
  // Object names carry the category.
  int sofas = 0;
  for (const auto& o : loaded.objects) sofas += o.category == "sofa";
  int expected = 0;
  for (const auto& o : house.scene.objects) expected += o.category == "sofa";
  EXPECT_EQ(sofas, expected);
  // A base colour survives the trip.
  bool found = false;
  for (const auto& m : loaded.materials)
    for (const auto& n : house.scene.materials)
      if (m.name == n.name && n.texture < 0) {
        EXPECT_NEAR(m.base_color[0], n.base_color[0], 1e-5) << m.name;
        found = true;
      }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace smartway::sim
