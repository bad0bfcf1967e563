#include "core/result_settings.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/json_io.h"
#include "core/mapped_file.h"

namespace smartway::core {
namespace fs = std::filesystem;

namespace {
bool isUnder(const std::string& key, const std::string& section) {
  return key == section ||
         (key.size() > section.size() && key.compare(0, section.size(), section) == 0 &&
          key[section.size()] == '.');
}

// One file into the hash; returns its size.
uint64_t hashFile(const fs::path& path, Fnv1a64& hash) {
  const MappedFile file(path);
  hash.addWords(file.bytes().data(), file.bytes().size());
  return file.bytes().size();
}

std::string contentOf(const fs::path& path) {
  Fnv1a64 hash;
  uint64_t bytes = 0;
  if (fs::is_directory(path)) {
    std::vector<fs::path> files;  // by relative name, so the order is the same on every machine
    for (const auto& entry : fs::recursive_directory_iterator(path))
      if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), path));
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      hash.add(f.generic_string()).add("\0", 1);
      bytes += hashFile(path / f, hash);
    }
  } else {
    bytes = hashFile(path, hash);
  }
  return std::to_string(bytes) + " bytes, fnv1a64 " + hash.hex();
}

std::string shown(const std::string& value) { return value.empty() ? "\"\"" : value; }

bool holdsResults(const fs::path& results) {
  std::error_code ec;
  if (fs::is_directory(results)) {
    for (const auto& entry : fs::recursive_directory_iterator(results, ec))
      if (entry.is_regular_file()) return true;
    return false;
  }
  return fs::is_regular_file(results) && fs::file_size(results, ec) > 0 && !ec;
}
}  // namespace

std::map<std::string, std::string> resultSettings(const Config& config,
                                                  const ResultSettingsOptions& options) {
  std::map<std::string, std::string> settings;
  for (auto& [key, value] : config.resolvedLeaves()) {
    const auto is = [&key = key](const std::string& k) { return isUnder(key, k); };
    if (std::any_of(options.free_keys.begin(), options.free_keys.end(), is)) continue;
    const bool content = std::find(options.content_keys.begin(), options.content_keys.end(), key) !=
                         options.content_keys.end();
    settings[key] = content && !value.empty() && fs::exists(value) ? contentOf(value) : value;
  }
  for (const auto& [name, file] : options.content_files)
    settings[name] = fs::exists(file) ? contentOf(file) : "no file";
  return settings;
}

void guardResultSettings(const fs::path& dir, const ResultSettingsOptions& options,
                         const std::map<std::string, std::string>& settings) {
  const fs::path results = dir / options.results_file, record = dir / kResultSettingsFile;
  const bool partial = !options.results_file.empty() && holdsResults(results);
  if (partial && !fs::exists(record)) {
    spdlog::warn(
        "{} has results but no {}: resuming them unchecked (a folder from before the "
        "rule that a resume keeps the settings)",
        results.string(), kResultSettingsFile);
  } else if (partial) {
    const auto j = readJson(record);
    std::map<std::string, std::string> before;
    try {
      before = j.at("settings").get<std::map<std::string, std::string>>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(record.string() + " is not a settings record (" + e.what() +
                       "): delete it to resume unchecked");
    }
    std::ostringstream differ;
    int differing = 0;
    for (const auto& [key, value] : settings) {
      const auto it = before.find(key);
      if (it == before.end()) {
        spdlog::warn("{}: {} is new since its results were made (now {})", record.string(), key,
                     shown(value));
      } else if (it->second != value) {
        differ << "\n  " << key << ": " << shown(it->second) << " -> " << shown(value);
        ++differing;
      }
    }
    for (const auto& [key, value] : before)
      if (!settings.count(key))
        spdlog::warn("{}: {} ({}) is no longer a setting", record.string(), key, shown(value));
    if (differing && !options.refuse_other_settings)
      spdlog::warn("{}: resuming {} under other settings; {} differ (then -> now):{}", dir.string(),
                   options.results_file, differing, differ.str());
    else if (differing)
      throw InputError(dir.string() + " holds results (" + options.results_file +
                       ") made with other settings; " + std::to_string(differing) +
                       " differ (then -> now):" + differ.str() +
                       "\nrerun with the settings they were made with, give another --out, or "
                       "delete " +
                       results.string() + " to start over");
  }
  writeJsonAtomic(record, {{"results_file", options.results_file}, {"settings", settings}});
}

}  // namespace smartway::core
