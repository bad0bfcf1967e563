#pragma once
// Tiny inline scenes for the simulator tests.
#include "sim/scene.h"

namespace smartway::sim::fixtures {

/// A floor of `size` x `size` metres centred on the origin, top at y = 0.
inline Scene floorScene(float size = 10.f) {
  Scene s;
  const int mat = s.addMaterial({"floor", {0.6f, 0.6f, 0.6f}, -1});
  const int obj = s.addObject({"floor_0", "floor", categoryIdOf("floor"), ""}, {}, {}, mat);
  s.addBox(obj, {-size / 2, -0.1f, -size / 2}, {size / 2, 0.f, size / 2}, mat);
  return s;
}

/// Adds a box object of category `category`; returns its object index.
inline int addBoxObject(Scene& s, const std::string& name, const Vec3& lo, const Vec3& hi,
                        std::array<float, 3> colour = {0.8f, 0.2f, 0.2f}) {
  const int mat = s.addMaterial({name, colour, -1});
  const int obj = s.addObject({name, "", categoryIdOf(name), ""}, {}, {}, mat);
  s.objects[obj].category = categoryIdOf(name) ? categoryNames()[categoryIdOf(name)] : "";
  s.addBox(obj, lo, hi, mat);
  return obj;
}

/// Floor with a wall along x at z = 0 from x = -5 to x = 3 (a 2 m gap at the +x end).
inline Scene wallScene() {
  Scene s = floorScene(10.f);
  addBoxObject(s, "wall_0", {-5.f, 0.f, -0.1f}, {3.f, 2.5f, 0.1f}, {0.9f, 0.9f, 0.9f});
  return s;
}

}  // namespace smartway::sim::fixtures
