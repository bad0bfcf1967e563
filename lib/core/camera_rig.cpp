#include "core/camera_rig.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/config.h"
#include "core/errors.h"
#include "core/geometry.h"

namespace smartway::core {

double CameraSpec::focalPx() const { return width / (2.0 * std::tan(degToRad(hfov_deg) / 2.0)); }

double CameraSpec::vfovDeg() const { return radToDeg(2.0 * std::atan(height / (2.0 * focalPx()))); }

float DepthSpec::encode(float z_m) const {
  const float lo = static_cast<float>(min_depth_m), hi = static_cast<float>(max_depth_m);
  const float z = std::clamp(std::isfinite(z_m) ? z_m : hi, lo, hi);
  return normalize ? (z - lo) / (hi - lo) : z;
}

float DepthSpec::decode(float stored) const {
  const float lo = static_cast<float>(min_depth_m), hi = static_cast<float>(max_depth_m);
  return normalize ? lo + stored * (hi - lo) : stored;
}

namespace {
void readCamera(const ConfigSection& s, CameraSpec& cam) {
  cam.width = s.getInt("width", cam.width, Bounds::between(8, 4096));
  cam.height = s.getInt("height", cam.height, Bounds::between(8, 4096));
  cam.hfov_deg = s.getDouble("hfov_deg", cam.hfov_deg, {0.0, 170.0, true});
}
}  // namespace

CameraRigConfig CameraRigConfig::fromConfig(const ConfigSection& section) {
  CameraRigConfig rig;
  rig.name = section.getString("name", rig.name);
  rig.num_views = section.getInt("num_views", rig.num_views, Bounds::between(1, 72));
  rig.camera_height_m =
      section.getDouble("camera_height_m", rig.camera_height_m, Bounds::between(0, 3));
  readCamera(section.section("rgb"), rig.rgb);
  const ConfigSection depth = section.section("depth");
  readCamera(depth, rig.depth);
  rig.depth.min_depth_m = depth.getDouble("min_depth_m", rig.depth.min_depth_m, Bounds::atLeast(0));
  rig.depth.max_depth_m = depth.getDouble("max_depth_m", rig.depth.max_depth_m, Bounds::positive());
  rig.depth.normalize = depth.getBool("normalize", rig.depth.normalize);
  if (rig.depth.max_depth_m <= rig.depth.min_depth_m)
    depth.fail("max_depth_m",
               "must be greater than min_depth_m (" + std::to_string(rig.depth.min_depth_m) + ")");
  return rig;
}

std::string CameraRigConfig::describe() const {
  std::ostringstream s;
  s << name << ": " << num_views << " views every " << 360.0 / num_views << " deg at "
    << camera_height_m << " m; RGB " << rgb.width << "x" << rgb.height << " HFOV " << rgb.hfov_deg
    << " (VFOV " << std::round(rgb.vfovDeg() * 10) / 10 << "); depth " << depth.width << "x"
    << depth.height << " HFOV " << depth.hfov_deg << ", " << depth.min_depth_m << "-"
    << depth.max_depth_m << " m" << (depth.normalize ? " normalised" : " metric");
  return s.str();
}

std::string CameraRigConfig::toJson() const {
  const nlohmann::json j = {
      {"name", name},
      {"num_views", num_views},
      {"camera_height_m", camera_height_m},
      {"rgb", {{"width", rgb.width}, {"height", rgb.height}, {"hfov_deg", rgb.hfov_deg}}},
      {"depth",
       {{"width", depth.width},
        {"height", depth.height},
        {"hfov_deg", depth.hfov_deg},
        {"min_depth_m", depth.min_depth_m},
        {"max_depth_m", depth.max_depth_m},
        {"normalize", depth.normalize}}}};
  return j.dump();
}

CameraRigConfig CameraRigConfig::fromJson(const std::string& text) {
  CameraRigConfig rig;
  std::string field;
  try {
    const auto j = nlohmann::json::parse(text);
    auto get = [&](const nlohmann::json& obj, const std::string& prefix, const char* key,
                   auto& out) {
      field = prefix + key;
      out = obj.at(key).get<std::decay_t<decltype(out)>>();
    };
    get(j, "", "name", rig.name);
    get(j, "", "num_views", rig.num_views);
    get(j, "", "camera_height_m", rig.camera_height_m);
    const auto& r = j.at("rgb");
    get(r, "rgb.", "width", rig.rgb.width);
    get(r, "rgb.", "height", rig.rgb.height);
    get(r, "rgb.", "hfov_deg", rig.rgb.hfov_deg);
    const auto& d = j.at("depth");
    get(d, "depth.", "width", rig.depth.width);
    get(d, "depth.", "height", rig.depth.height);
    get(d, "depth.", "hfov_deg", rig.depth.hfov_deg);
    get(d, "depth.", "min_depth_m", rig.depth.min_depth_m);
    get(d, "depth.", "max_depth_m", rig.depth.max_depth_m);
    get(d, "depth.", "normalize", rig.depth.normalize);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("camera rig JSON" +
                     (field.empty() ? std::string() : " (field '" + field + "')") + ": " +
                     e.what());
  }
  if (rig.num_views < 1 || rig.num_views > 72 || rig.rgb.width < 1 || rig.rgb.height < 1 ||
      rig.depth.width < 1 || rig.depth.height < 1 || rig.rgb.width > 4096 ||
      rig.rgb.height > 4096 || rig.depth.width > 4096 || rig.depth.height > 4096)
    throw InputError("camera rig JSON: view count or image size out of range: " + text);
  return rig;
}

}  // namespace smartway::core
