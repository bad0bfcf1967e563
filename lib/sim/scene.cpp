#include "sim/scene.h"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>

#include "core/errors.h"
#include "core/json_io.h"

namespace smartway::sim {
namespace fs = std::filesystem;
using core::InputError;

bool isStructureCategory(const std::string& name) {
  return name.empty() || name == "unknown" || name == "floor" || name == "wall" ||
         name == "ceiling";
}

const std::vector<std::string>& categoryNames() {
  // Structure first, then the HouseGenerator catalogue, then common MP3D classes.
  static const std::vector<std::string> names = {
      "unknown",    "floor",    "wall",       "ceiling",   "door",   "bed",     "sofa",
      "armchair",   "table",    "chair",      "desk",      "fridge", "stove",   "sink",
      "toilet",     "bathtub",  "tv",         "bookshelf", "plant",  "lamp",    "wardrobe",
      "cabinet",    "counter",  "nightstand", "rug",       "shelf",  "box",     "stairs",
      "window",     "mirror",   "picture",    "shower",    "towel",  "cushion", "seating",
      "appliances", "furniture"};
  return names;
}

int categoryIdOf(const std::string& name) {
  std::string base;
  for (char c : name) {
    if (std::isalpha(static_cast<unsigned char>(c)))
      base += static_cast<char>(std::tolower(c));
    else if (!base.empty())
      break;  // "chair_3", "Chair.001" -> "chair"
  }
  const auto& names = categoryNames();
  const auto it = std::find(names.begin() + 1, names.end(), base);
  return it == names.end() ? 0 : static_cast<int>(it - names.begin());
}

void Bounds3::extend(const Vec3& p) {
  min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
  max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
}

Bounds3 Scene::bounds() const {
  Bounds3 b;
  for (const auto& v : vertices) b.extend(v);
  return b;
}

int Scene::addMaterial(const Material& material) {
  materials.push_back(material);
  return static_cast<int>(materials.size()) - 1;
}

int Scene::addObject(const SceneObject& object, const std::vector<Vec3>& verts,
                     const std::vector<std::array<uint32_t, 3>>& tris, int material,
                     const std::vector<std::array<float, 2>>& object_uvs) {
  objects.push_back(object);
  const int id = static_cast<int>(objects.size()) - 1;
  const auto base = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), verts.begin(), verts.end());
  if (!object_uvs.empty() || !uvs.empty()) {
    uvs.resize(base, {0.f, 0.f});
    if (object_uvs.empty())
      uvs.resize(vertices.size(), {0.f, 0.f});
    else
      uvs.insert(uvs.end(), object_uvs.begin(), object_uvs.end());
  }
  if (!colors.empty()) colors.resize(vertices.size(), {255, 255, 255});
  for (const auto& t : tris) {
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    triangle_object.push_back(id);
    triangle_material.push_back(material);
  }
  return id;
}

void Scene::addBox(int object, const Vec3& lo, const Vec3& hi, int material) {
  const auto base = static_cast<uint32_t>(vertices.size());
  for (int i = 0; i < 8; ++i)
    vertices.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  if (!uvs.empty()) uvs.resize(vertices.size(), {0.f, 0.f});
  if (!colors.empty()) colors.resize(vertices.size(), {255, 255, 255});
  // Outward-facing, counter-clockwise seen from outside.
  // Corner i has x from bit 0, y from bit 1, z from bit 2.
  static const uint32_t faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},   // -z, +z
                                        {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},   // -y, +y
                                        {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};  // -x, +x
  for (const auto& f : faces) {
    triangles.push_back({base + f[0], base + f[1], base + f[2]});
    triangle_object.push_back(object);
    triangle_material.push_back(material);
  }
}

UpAxis parseUpAxis(const std::string& text) {
  std::string lower = text;
  for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (const auto axis = core::enumFromName(kUpAxisNames, lower)) return *axis;
  throw InputError("up axis must be 'y' or 'z', got '" + text + "'");
}

namespace {

struct Loader {
  const aiScene* ai;
  fs::path dir;
  SceneLoadOptions options;
  Scene scene;
  std::map<unsigned, int> material_map;  // assimp material -> scene material
  std::map<std::string, int> texture_ids;

  Vec3 convert(const aiVector3D& p) const {
    const float s = static_cast<float>(options.scale);
    if (options.up_axis == UpAxis::Z) return Vec3{p.x, p.z, -p.y} * s;  // a rotation: keeps winding
    return Vec3{p.x, p.y, p.z} * s;
  }

  int texture(const std::string& path) {
    if (path.empty()) return -1;
    if (auto it = texture_ids.find(path); it != texture_ids.end()) return it->second;
    core::ImageU8 image;
    if (path[0] == '*' || ai->GetEmbeddedTexture(path.c_str())) {
      const aiTexture* tex = ai->GetEmbeddedTexture(path.c_str());
      if (!tex) return -1;
      if (tex->mHeight == 0) {
        image = core::decodeRgb(reinterpret_cast<const uint8_t*>(tex->pcData), tex->mWidth);
      } else {  // uncompressed BGRA texels
        image = core::ImageU8(static_cast<int>(tex->mWidth), static_cast<int>(tex->mHeight), 3);
        for (unsigned i = 0; i < tex->mWidth * tex->mHeight; ++i) {
          image.data[i * 3 + 0] = tex->pcData[i].r;
          image.data[i * 3 + 1] = tex->pcData[i].g;
          image.data[i * 3 + 2] = tex->pcData[i].b;
        }
      }
    } else {
      const fs::path file = dir / path;
      if (!fs::exists(file)) return -1;  // a missing texture falls back to the base colour
      image = core::readRgb(file);
    }
    if (image.empty()) return -1;
    scene.textures.push_back(std::move(image));
    const int id = static_cast<int>(scene.textures.size()) - 1;
    texture_ids[path] = id;
    return id;
  }

  int material(unsigned index) {
    auto it = material_map.find(index);
    if (it != material_map.end()) return it->second;
    const aiMaterial* m = ai->mMaterials[index];
    Material out;
    out.name = m->GetName().C_Str();
    aiColor4D c;
    if (m->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS ||
        m->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
      out.base_color = {c.r, c.g, c.b};
    aiString tex_path;
    if (m->GetTexture(aiTextureType_BASE_COLOR, 0, &tex_path) == AI_SUCCESS ||
        m->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) == AI_SUCCESS)
      out.texture = texture(tex_path.C_Str());
    const int id = scene.addMaterial(out);
    material_map[index] = id;
    return id;
  }

  void node(const aiNode* n, const aiMatrix4x4& parent) {
    const aiMatrix4x4 transform = parent * n->mTransformation;
    if (n->mNumMeshes > 0) {
      SceneObject obj;
      obj.name = n->mName.C_Str();
      if (obj.name.empty()) obj.name = ai->mMeshes[n->mMeshes[0]]->mName.C_Str();
      obj.category_id = categoryIdOf(obj.name);
      if (obj.category_id == 0)
        obj.category_id = categoryIdOf(ai->mMeshes[n->mMeshes[0]]->mName.C_Str());
      obj.category = obj.category_id ? categoryNames()[obj.category_id] : "";
      scene.objects.push_back(obj);
      const int object_id = static_cast<int>(scene.objects.size()) - 1;
      for (unsigned k = 0; k < n->mNumMeshes; ++k)
        mesh(ai->mMeshes[n->mMeshes[k]], transform, object_id);
    }
    for (unsigned i = 0; i < n->mNumChildren; ++i) node(n->mChildren[i], transform);
  }

  void mesh(const aiMesh* m, const aiMatrix4x4& transform, int object_id) {
    const int mat = material(m->mMaterialIndex);
    const auto base = static_cast<uint32_t>(scene.vertices.size());
    const bool has_uv = m->HasTextureCoords(0);
    const bool has_color = m->HasVertexColors(0);
    if (has_uv && scene.uvs.size() < base) scene.uvs.resize(base, {0.f, 0.f});
    if (has_color && scene.colors.size() < base) scene.colors.resize(base, {255, 255, 255});
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      scene.vertices.push_back(convert(transform * m->mVertices[i]));
      if (!scene.uvs.empty())
        scene.uvs.push_back(
            has_uv ? std::array<float, 2>{m->mTextureCoords[0][i].x, m->mTextureCoords[0][i].y}
                   : std::array<float, 2>{0.f, 0.f});
      if (!scene.colors.empty()) {
        std::array<uint8_t, 3> rgb{255, 255, 255};
        if (has_color) {
          const aiColor4D& c = m->mColors[0][i];
          rgb = {static_cast<uint8_t>(std::clamp(c.r, 0.f, 1.f) * 255 + 0.5f),
                 static_cast<uint8_t>(std::clamp(c.g, 0.f, 1.f) * 255 + 0.5f),
                 static_cast<uint8_t>(std::clamp(c.b, 0.f, 1.f) * 255 + 0.5f)};
        }
        scene.colors.push_back(rgb);
      }
    }
    // A negative determinant (mirroring node) flips winding; undo it so normals stay outward.
    const bool mirrored = transform.Determinant() < 0;
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      scene.triangles.push_back(
          mirrored ? std::array<uint32_t, 3>{base + face.mIndices[0], base + face.mIndices[2],
                                             base + face.mIndices[1]}
                   : std::array<uint32_t, 3>{base + face.mIndices[0], base + face.mIndices[1],
                                             base + face.mIndices[2]});
      scene.triangle_object.push_back(object_id);
      scene.triangle_material.push_back(mat);
    }
  }
};

// A HouseGenerator sidecar (<stem>.json) labels objects with their category and room.
void applySidecar(const fs::path& mesh_path, Scene& scene) {
  fs::path sidecar = mesh_path;
  sidecar.replace_extension(".json");
  if (!fs::exists(sidecar)) return;
  const auto j = core::readJson(sidecar);
  if (!j.contains("objects") || !j["objects"].is_array()) return;
  std::map<std::string, const nlohmann::json*> by_name;
  for (const auto& o : j["objects"]) by_name[o.value("name", "")] = &o;
  for (auto& obj : scene.objects) {
    auto it = by_name.find(obj.name);
    if (it == by_name.end()) continue;
    const auto& o = *it->second;
    if (o.contains("category")) {
      obj.category = o["category"].get<std::string>();
      obj.category_id = categoryIdOf(obj.category);
    }
    obj.room = o.value("room", "");
  }
}

}  // namespace

Scene loadScene(const fs::path& path, const SceneLoadOptions& options) {
  if (!fs::exists(path)) throw InputError("scene file not found: " + path.string());
  if (!(options.scale > 0)) throw InputError("scene scale must be positive");
  Assimp::Importer importer;
  const aiScene* ai =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (!ai || !ai->mRootNode)
    throw InputError("cannot load scene " + path.string() + ": " + importer.GetErrorString());
  Loader loader{ai, path.parent_path(), options, {}, {}, {}};
  loader.node(ai->mRootNode, aiMatrix4x4());
  if (loader.scene.triangles.empty()) throw InputError("scene has no triangles: " + path.string());
  applySidecar(path, loader.scene);
  return std::move(loader.scene);
}

}  // namespace smartway::sim
