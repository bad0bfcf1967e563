#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// CameraRig: the panorama sensor suite (docs/reference.md section 2).
//
// `num_views` views, view k facing k * (360 / num_views) deg CLOCKWISE of the agent's forward
// direction (view 0 = forward). Each view has an RGB and a depth pinhole camera at the same
// pose, `camera_height_m` above the agent's base. Pixels are square: the vertical field of view
// follows from the HFOV and the aspect ratio. Depth is z-depth (along the optical axis),
// clipped to [min_depth_m, max_depth_m] and, when `normalize` is set, mapped to [0, 1] as
// (z - min) / (max - min), habitat's DEPTH_SENSOR normalisation.
#include <string>

namespace smartway::core {

class ConfigSection;

/// One pinhole camera.
struct CameraSpec {
  int width = 224;       ///< pixels, [8, 4096]
  int height = 224;      ///< pixels, [8, 4096]
  double hfov_deg = 90;  ///< horizontal field of view, degrees, (0, 170]

  /// Focal length in pixels (fx = fy, square pixels).
  double focalPx() const;
  bool operator==(const CameraSpec& o) const {
    return width == o.width && height == o.height && hfov_deg == o.hfov_deg;
  }
  bool operator!=(const CameraSpec& o) const { return !(*this == o); }
  /// Vertical field of view implied by the aspect ratio, degrees.
  double vfovDeg() const;
  double cx() const { return width / 2.0; }
  double cy() const { return height / 2.0; }
};

struct DepthSpec : CameraSpec {
  double min_depth_m = 0.0;   ///< metres, >= 0; nearer returns clip to it
  double max_depth_m = 10.0;  ///< metres, > min_depth_m; farther returns and misses clip to it
  bool normalize = true;      ///< store (z - min) / (max - min) in [0, 1] instead of metres

  /// Clips a metric z-depth and applies the normalisation.
  float encode(float z_m) const;
  /// Inverse of encode (metres).
  float decode(float stored) const;

  bool operator==(const DepthSpec& o) const {
    return CameraSpec::operator==(o) && min_depth_m == o.min_depth_m &&
           max_depth_m == o.max_depth_m && normalize == o.normalize;
  }
  bool operator!=(const DepthSpec& o) const { return !(*this == o); }
};

struct CameraRigConfig {
  std::string name = "r2r_habitat";
  int num_views = 12;             ///< views around the agent, [1, 72]; 12 for every model here
  double camera_height_m = 1.25;  ///< optical centre above the agent's base, metres, [0, 3]
  CameraSpec rgb{224, 224, 90};
  DepthSpec depth{{256, 256, 90}, 0.0, 10.0, true};

  /// Reads a rig section; missing keys keep the R2R habitat defaults above.
  static CameraRigConfig fromConfig(const ConfigSection& section);
  /// View k's clockwise bearing in degrees.
  double viewBearingDeg(int view) const { return view * 360.0 / num_views; }
  /// One-line human description.
  std::string describe() const;

  /// The JSON object datasets and caches store (every field above, same names).
  std::string toJson() const;
  /// Inverse of toJson. InputError naming the field for a malformed or incomplete text.
  static CameraRigConfig fromJson(const std::string& json);

  /// Same sensors: every field but the name (a renamed preset renders the same images).
  bool operator==(const CameraRigConfig& o) const {
    return num_views == o.num_views && camera_height_m == o.camera_height_m && rgb == o.rgb &&
           depth == o.depth;
  }
  bool operator!=(const CameraRigConfig& o) const { return !(*this == o); }
};

}  // namespace smartway::core
