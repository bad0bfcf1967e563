#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// Scene: a triangle soup in the habitat world frame (Y up, metres) with the appearance and
// semantics the renderer needs. Loaded with Assimp from .glb/.gltf/.obj/.ply, or built by the
// HouseGenerator. One object per mesh node: its category gives the semantic class.
//
// This layer never touches a GPU or a window; everything is CPU ray casting (Embree).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/geometry.h"
#include "core/image.h"

namespace smartway::sim {

using core::Vec3;

/// Semantic classes the toolkit knows (index = category id; 0 = unknown / background).
const std::vector<std::string>& categoryNames();
/// The building itself (floor, wall, ceiling, unknown or no category): never a landmark or tag.
bool isStructureCategory(const std::string& name);
/// Category id of a name ("chair", "chair_3", "Chair.001" -> chair); 0 when unknown.
int categoryIdOf(const std::string& name);

struct Material {
  std::string name;
  std::array<float, 3> base_color{0.8f, 0.8f, 0.8f};  ///< linear RGB in [0, 1]
  int texture = -1;                                   ///< index into Scene::textures or -1
};

struct SceneObject {
  std::string name;      ///< node name ("sofa_2")
  std::string category;  ///< category name ("sofa"), "" when unknown
  int category_id = 0;
  std::string room;  ///< room label when known ("kitchen_1")
};

struct Bounds3 {
  Vec3 min{1e30f, 1e30f, 1e30f}, max{-1e30f, -1e30f, -1e30f};
  void extend(const Vec3& p);
  Vec3 size() const { return max - min; }
  Vec3 center() const { return (min + max) * 0.5f; }
  bool valid() const { return min.x <= max.x; }
};

/// A plain value; read it from any number of threads once built.
struct Scene {
  std::vector<Vec3> vertices;
  std::vector<std::array<float, 2>> uvs;       ///< per vertex; empty when no material is textured
  std::vector<std::array<uint8_t, 3>> colors;  ///< per-vertex RGB; empty when the file has none
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<int32_t> triangle_object;    ///< object index per triangle
  std::vector<int32_t> triangle_material;  ///< material index per triangle
  std::vector<SceneObject> objects;
  std::vector<Material> materials;
  std::vector<core::ImageU8> textures;  ///< RGB

  Bounds3 bounds() const;
  size_t triangleCount() const { return triangles.size(); }
  /// Appends a triangle mesh as one object; returns the object index.
  int addObject(const SceneObject& object, const std::vector<Vec3>& vertices,
                const std::vector<std::array<uint32_t, 3>>& triangles, int material,
                const std::vector<std::array<float, 2>>& uvs = {});
  /// Appends an axis-aligned box (12 triangles) to an existing object.
  void addBox(int object, const Vec3& min, const Vec3& max, int material);
  int addMaterial(const Material& material);
};

enum class UpAxis { Y, Z };
inline constexpr core::EnumName<UpAxis> kUpAxisNames[] = {{UpAxis::Y, "y"}, {UpAxis::Z, "z"}};

struct SceneLoadOptions {
  UpAxis up_axis = UpAxis::Y;  ///< Z for MP3D and simple_room.glb: (x, y, z) -> (x, z, -y)
  double scale = 1.0;          ///< uniform scale applied after the axis conversion
};

/// Loads a mesh file; InputError for a missing, unreadable or triangle-less file.
Scene loadScene(const std::filesystem::path& path, const SceneLoadOptions& options = {});

/// "y" / "z" (either case, a command line's) -> UpAxis; InputError otherwise.
UpAxis parseUpAxis(const std::string& text);

}  // namespace smartway::sim
