#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// JSON files: atomic writes and reads with clear errors. Include only where JSON is needed
// (nlohmann/json is a heavy header).
#include <filesystem>
#include <nlohmann/json.hpp>

namespace smartway::core {

/// Writes `value` pretty-printed to `path` atomically.
void writeJsonAtomic(const std::filesystem::path& path, const nlohmann::json& value);
/// Reads a JSON file (plain or .gz); InputError naming the file on a missing file or bad JSON.
nlohmann::json readJson(const std::filesystem::path& path);

}  // namespace smartway::core
