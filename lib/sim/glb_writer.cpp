#include "sim/glb_writer.h"

#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace smartway::sim {
namespace {

constexpr int kFloat = 5126, kUint32 = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct BinBuilder {
  std::string bytes;
  nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array();

  int view(const void* data, size_t size, int target) {
    while (bytes.size() % 4) bytes.push_back('\0');
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
    if (target) v["target"] = target;
    bytes.append(static_cast<const char*>(data), size);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }

  int floats(const std::vector<float>& data, int components, bool with_bounds) {
    const int v = view(data.data(), data.size() * sizeof(float), kArrayBuffer);
    static const char* types[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    nlohmann::json a = {{"bufferView", v},
                        {"componentType", kFloat},
                        {"count", data.size() / components},
                        {"type", types[components]}};
    if (with_bounds) {  // glTF requires min/max on POSITION
      std::vector<float> lo(components, 1e30f), hi(components, -1e30f);
      for (size_t i = 0; i < data.size(); ++i) {
        lo[i % components] = std::min(lo[i % components], data[i]);
        hi[i % components] = std::max(hi[i % components], data[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }

  int indices(const std::vector<uint32_t>& data) {
    const int v = view(data.data(), data.size() * sizeof(uint32_t), kElementArrayBuffer);
    accessors.push_back({{"bufferView", v},
                         {"componentType", kUint32},
                         {"count", data.size()},
                         {"type", "SCALAR"}});
    return static_cast<int>(accessors.size()) - 1;
  }
};

void appendChunk(std::string& out, const std::string& payload, uint32_t type, char pad) {
  std::string body = payload;
  while (body.size() % 4) body.push_back(pad);
  const uint32_t len = static_cast<uint32_t>(body.size());
  out.append(reinterpret_cast<const char*>(&len), 4);
  out.append(reinterpret_cast<const char*>(&type), 4);
  out += body;
}

}  // namespace

void writeGlb(const std::filesystem::path& path, const Scene& scene) {
  BinBuilder bin;
  nlohmann::json images = nlohmann::json::array(), textures = nlohmann::json::array();
  for (const auto& tex : scene.textures) {
    const auto png = core::encodeRgb(tex, ".png");
    images.push_back(
        {{"bufferView", bin.view(png.data(), png.size(), 0)}, {"mimeType", "image/png"}});
    textures.push_back({{"source", images.size() - 1}});
  }
  nlohmann::json materials = nlohmann::json::array();
  for (const auto& m : scene.materials) {
    nlohmann::json pbr = {
        {"baseColorFactor", {m.base_color[0], m.base_color[1], m.base_color[2], 1.0}},
        {"metallicFactor", 0.0},
        {"roughnessFactor", 1.0}};
    if (m.texture >= 0) pbr["baseColorTexture"] = {{"index", m.texture}};
    materials.push_back({{"name", m.name}, {"pbrMetallicRoughness", pbr}});
  }
  if (materials.empty()) materials.push_back({{"name", "default"}});

  // Triangles grouped by object, then material.
  std::vector<std::map<int, std::vector<size_t>>> groups(scene.objects.size());
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    groups[scene.triangle_object[t]][std::max(0, scene.triangle_material[t])].push_back(t);

  nlohmann::json nodes = nlohmann::json::array(), meshes = nlohmann::json::array();
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    if (groups[o].empty()) continue;
    nlohmann::json primitives = nlohmann::json::array();
    for (const auto& [material, tris] : groups[o]) {
      std::map<uint32_t, uint32_t> local;
      std::vector<float> pos, uv, col;
      std::vector<uint32_t> idx;
      for (size_t t : tris)
        for (uint32_t v : scene.triangles[t]) {
          auto [it, fresh] = local.emplace(v, static_cast<uint32_t>(local.size()));
          if (fresh) {
            const Vec3& p = scene.vertices[v];
            pos.insert(pos.end(), {p.x, p.y, p.z});
            if (!scene.uvs.empty()) uv.insert(uv.end(), {scene.uvs[v][0], scene.uvs[v][1]});
            if (!scene.colors.empty())
              for (int c = 0; c < 3; ++c) col.push_back(scene.colors[v][c] / 255.f);
          }
          idx.push_back(it->second);
        }
      nlohmann::json attributes = {{"POSITION", bin.floats(pos, 3, /*with_bounds=*/true)}};
      if (!uv.empty()) attributes["TEXCOORD_0"] = bin.floats(uv, 2, /*with_bounds=*/false);
      if (!col.empty()) attributes["COLOR_0"] = bin.floats(col, 3, /*with_bounds=*/false);
      primitives.push_back(
          {{"attributes", attributes}, {"indices", bin.indices(idx)}, {"material", material}});
    }
    meshes.push_back({{"name", scene.objects[o].name}, {"primitives", primitives}});
    nodes.push_back({{"name", scene.objects[o].name}, {"mesh", meshes.size() - 1}});
  }
  nlohmann::json scene_nodes = nlohmann::json::array();
  for (size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);

  nlohmann::json doc = {{"asset", {{"version", "2.0"}, {"generator", "smartway-cpp"}}},
                        {"scene", 0},
                        {"scenes", {{{"nodes", scene_nodes}}}},
                        {"nodes", nodes},
                        {"meshes", meshes},
                        {"materials", materials},
                        {"accessors", bin.accessors},
                        {"bufferViews", bin.views},
                        {"buffers", {{{"byteLength", bin.bytes.size()}}}}};
  if (!images.empty()) {
    doc["images"] = images;
    doc["textures"] = textures;
  }
  std::string chunks;
  appendChunk(chunks, doc.dump(), 0x4E4F534A, ' ');  // "JSON"
  appendChunk(chunks, bin.bytes, 0x004E4942, '\0');  // "BIN\0"
  std::string out = "glTF";
  const uint32_t version = 2, total = static_cast<uint32_t>(12 + chunks.size());
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&total), 4);
  out += chunks;
  core::writeFileAtomic(path, out);
}

}  // namespace smartway::sim
