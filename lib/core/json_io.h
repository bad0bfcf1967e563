#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// JSON files: atomic writes and reads with clear errors. Include only where JSON is needed
// (nlohmann/json is a heavy header).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/geometry.h"

namespace smartway::core {

/// Writes `value` pretty-printed to `path` atomically.
void writeJsonAtomic(const std::filesystem::path& path, const nlohmann::json& value);
/// Reads a JSON file (plain or .gz); InputError naming the file on a missing file or bad JSON.
/// A .gz that inflates past this many bytes is refused (a decompression bomb), not read.
inline constexpr size_t kMaxInflatedJsonBytes = size_t{2} << 30;
nlohmann::json readJson(const std::filesystem::path& path);

/// A point as [x, y, z].
nlohmann::json vec3Json(const Vec3& v);
/// A point from [x, y, z]; InputError "<what> must be [x, y, z] of finite numbers" otherwise.
Vec3 vec3FromJson(const nlohmann::json& j, const std::string& what);

/// An int from a JSON number, as nlohmann's get<int> converts one (a fraction truncated), except
/// that a number outside int's range (or not finite) is InputError "<what> is not a number in
/// int's range" instead of a conversion whose result C++ leaves undefined (the fuzzer's find:
/// "step": 6.7e55).
int intFromJson(const nlohmann::json& j, const std::string& what);

}  // namespace smartway::core
