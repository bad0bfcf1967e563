#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// Writes a Scene as binary glTF 2.0 (.glb, Y up, metres) that any glTF viewer opens and
// loadScene reads back: one node and mesh per object (named after it), one primitive per
// material, base colours as baseColorFactor, textures embedded as PNG.
#include <filesystem>

#include "sim/scene.h"

namespace smartway::sim {

/// Writes `scene` to `path` atomically.
void writeGlb(const std::filesystem::path& path, const Scene& scene);

}  // namespace smartway::sim
