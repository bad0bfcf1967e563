#include "core/json_io.h"

#include <cmath>
#include <limits>

#include <zlib.h>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace smartway::core {
namespace fs = std::filesystem;

void writeJsonAtomic(const fs::path& path, const nlohmann::json& value) {
  writeFileAtomic(path, value.dump(2) + "\n");
}

namespace {
std::string readGzip(const fs::path& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError("cannot open file: " + path.string());
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) {
    out.append(buf, static_cast<size_t>(n));
    if (out.size() > kMaxInflatedJsonBytes) {
      gzclose(f);
      throw InputError(path.string() + " inflates past " +
                       std::to_string(kMaxInflatedJsonBytes >> 20) +
                       " MiB; refusing it (a corrupt or hostile file?)");
    }
  }
  int err = 0;
  const char* msg = gzerror(f, &err);
  const std::string why = (n < 0 || err < 0) ? std::string(msg ? msg : "read error") : "";
  gzclose(f);
  if (!why.empty()) throw InputError("corrupt gzip file " + path.string() + ": " + why);
  return out;
}
}  // namespace

nlohmann::json readJson(const fs::path& path) {
  if (!fs::exists(path)) throw InputError("file not found: " + path.string());
  const std::string text = path.extension() == ".gz" ? readGzip(path) : readFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse errors, and numbers out of range (1e832)
    throw InputError("invalid JSON in " + path.string() + ": " + e.what());
  }
}

nlohmann::json vec3Json(const Vec3& v) { return {v.x, v.y, v.z}; }

Vec3 vec3FromJson(const nlohmann::json& j, const std::string& what) {
  bool ok = j.is_array() && j.size() == 3;
  for (size_t i = 0; ok && i < 3; ++i) ok = j[i].is_number() && std::isfinite(j[i].get<float>());
  if (!ok)
    throw InputError(what + " must be [x, y, z] of finite numbers, got " + j.dump().substr(0, 80));
  return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()};
}

int intFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_number()) return j.get<int>();  // nlohmann's own type error, as before
  constexpr auto lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  bool ok;
  if (j.is_number_unsigned()) {
    ok = j.get<uint64_t>() <= static_cast<uint64_t>(hi);
  } else if (j.is_number_integer()) {
    ok = j.get<int64_t>() >= lo && j.get<int64_t>() <= hi;
  } else {
    const double v = j.get<double>();
    ok = std::isfinite(v) && v > lo - 1.0 && v < hi + 1.0;  // what truncates into range
  }
  if (!ok)
    throw InputError(what + " is not a number in int's range, got " + j.dump().substr(0, 80));
  return j.get<int>();
}

}  // namespace smartway::core
