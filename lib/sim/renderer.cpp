#include "sim/renderer.h"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/errors.h"
#include "core/thread_pool.h"

namespace smartway::sim {
using core::Vec3;

namespace {
constexpr int kTile = 4;  // 4x4 pixel packets for rtcIntersect16

void embreeError(void*, RTCError code, const char* message) {
  spdlog::error("embree error {}: {}", static_cast<int>(code), message ? message : "");
}

struct Hit {
  float t;      // z-depth, inf on a miss
  int prim;     // triangle index, -1 on a miss
  float u, v;   // barycentrics of vertices 1 and 2
  Vec3 normal;  // unnormalised geometric normal
  Vec3 dir;     // world ray direction (unnormalised)
};

// One traced 4x4 packet: lane i is pixel (x0 + i % 4, y0 + i / 4), inside the image where
// active[i]. Embree writes the hit fields only where a ray hits; on a miss they keep what they
// held (finite: zeroed per row, then earlier hits).
struct Packet {
  const RTCRayHit16& rh;
  const int* active;
  int x0, y0;

  int x(int i) const { return x0 + i % kTile; }
  int y(int i) const { return y0 + i / kTile; }
  bool hits(int i) const { return rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID; }
  Hit hit(int i) const {
    Hit h;
    h.t = hits(i) ? rh.ray.tfar[i] : std::numeric_limits<float>::infinity();
    h.prim = hits(i) ? static_cast<int>(rh.hit.primID[i]) : -1;
    h.u = rh.hit.u[i];
    h.v = rh.hit.v[i];
    h.normal = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
    h.dir = {rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]};
    return h;
  }
};
}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RendererOptions options;
  mutable core::ThreadPool pool;

  explicit Impl(RendererOptions o) : options(o), pool(o.threads) {}
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  // Casts one row of 4x4 packets of the camera's rays, calling on_packet(packet) for each.
  template <typename OnPacket>
  void traceRow(const CameraPose& pose, const core::CameraSpec& cam, int tr,
                OnPacket&& on_packet) const {
    const float f = static_cast<float>(cam.focalPx());
    const float cx = static_cast<float>(cam.cx()), cy = static_cast<float>(cam.cy());
    const float c = static_cast<float>(std::cos(pose.yaw)),
                s = static_cast<float>(std::sin(pose.yaw));
    const int tile_cols = (cam.width + kTile - 1) / kTile;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    // What Embree never writes is set once per row; per packet only the directions, tfar and
    // the hit ids change (profiled: the per-ray setup was a third of an RGB view's time).
    RTCRayHit16 rh;
    alignas(64) int valid
        [16];  // Embree: the valid mask of rtcIntersect16 must be 64-byte aligned (AVX-512 loads fault otherwise)
    float dy[16];
    for (int i = 0; i < 16; ++i) {
      rh.ray.org_x[i] = pose.position.x;
      rh.ray.org_y[i] = pose.position.y;
      rh.ray.org_z[i] = pose.position.z;
      rh.ray.tnear[i] = 0.f;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.flags[i] = 0;
      rh.ray.time[i] = 0.f;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.hit.Ng_x[i] = rh.hit.Ng_y[i] = rh.hit.Ng_z[i] = rh.hit.u[i] = rh.hit.v[i] = 0.f;
      const int row_in_tile = i / kTile;  // packet lane i is row i / 4, column i % 4
      dy[i] = -(tr * kTile + row_in_tile + 0.5f - cy) / f;
    }
    for (int tc = 0; tc < tile_cols; ++tc) {
      for (int i = 0; i < 16; ++i) {
        const int x = tc * kTile + (i % kTile), y = tr * kTile + (i / kTile);
        valid[i] = (x < cam.width && y < cam.height) ? -1 : 0;
        // Camera-space direction (dx, dy, -1), rotated by yaw about +Y into the world.
        const float dx = (x + 0.5f - cx) / f;  // a division, as before: renders stay bit-identical
        rh.ray.dir_x[i] = dx * c - s;
        rh.ray.dir_y[i] = dy[i];
        rh.ray.dir_z[i] = -dx * s - c;
        rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &rh);
      on_packet(Packet{rh, valid, tc * kTile, tr * kTile});
    }
  }

  // Every tile row of the camera (in parallel unless `serial`), calling fn(x, y, hit) for each
  // pixel.
  template <typename Fn>
  void trace(const CameraPose& pose, const core::CameraSpec& cam, Fn&& fn,
             bool serial = false) const {
    tracePackets(
        pose, cam,
        [&](const Packet& p) {
          for (int i = 0; i < 16; ++i)
            if (p.active[i]) fn(p.x(i), p.y(i), p.hit(i));
        },
        serial);
  }

  // As trace(), one call per packet.
  template <typename OnPacket>
  void tracePackets(const CameraPose& pose, const core::CameraSpec& cam, OnPacket&& on_packet,
                    bool serial) const {
    const int tile_rows = (cam.height + kTile - 1) / kTile;
    auto row = [&](int tr) { traceRow(pose, cam, tr, on_packet); };
    if (serial) {
      for (int tr = 0; tr < tile_rows; ++tr) row(tr);
    } else {
      pool.parallelFor(tile_rows, row);
    }
  }
};

Renderer::Renderer(const Scene& scene, RendererOptions options)
    : impl_(std::make_unique<Impl>(options)), scene_(scene) {
  if (scene.triangles.empty()) throw core::InputError("Renderer: the scene has no triangles");
  impl_->device = rtcNewDevice("threads=1");  // our pool parallelises; Embree builds serially
  if (!impl_->device) throw core::EnvironmentError("Embree: cannot create device");
  rtcSetDeviceErrorFunction(impl_->device, embreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        scene.vertices.size()));
  for (size_t i = 0; i < scene.vertices.size(); ++i) {
    v[3 * i] = scene.vertices[i].x;
    v[3 * i + 1] = scene.vertices[i].y;
    v[3 * i + 2] = scene.vertices[i].z;
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             scene.triangles.size()));
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) idx[3 * t + k] = scene.triangles[t][k];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcCommitScene(impl_->scene);  // without it every ray misses, silently
}

Renderer::~Renderer() = default;

int Renderer::threads() const { return impl_->pool.size(); }

namespace {
// floorf without the libm call: this portable build has no SSE4.1 `roundss`, so std::floor
// became two calls per textured pixel, and each call made the shading spill its registers.
// Equal to std::floor for every float (|x| >= 2^23 is integral already; NaN stays NaN) except
// -0, which gives +0; `x - floor(x)` is then -0 against +0, and both pick texel column 0.
float floorOf(float x) {
  if (!(std::abs(x) < 8388608.f)) return x;
  const float t = static_cast<float>(static_cast<int32_t>(x));
  return t > x ? t - 1.f : t;
}

std::array<float, 3> surfaceColour(const Scene& scene, const Hit& h) {
  const int mat = scene.triangle_material[h.prim];
  std::array<float, 3> c =
      mat >= 0 ? scene.materials[mat].base_color : std::array<float, 3>{0.8f, 0.8f, 0.8f};
  const auto& tri = scene.triangles[h.prim];
  const float w0 = 1.f - h.u - h.v;
  if (mat >= 0 && scene.materials[mat].texture >= 0 && !scene.uvs.empty()) {
    const core::ImageU8& tex = scene.textures[scene.materials[mat].texture];
    const auto &a = scene.uvs[tri[0]], &b = scene.uvs[tri[1]], &d = scene.uvs[tri[2]];
    float tu = w0 * a[0] + h.u * b[0] + h.v * d[0];
    float tv = w0 * a[1] + h.u * b[1] + h.v * d[1];
    tu -= floorOf(tu);  // repeat
    tv -= floorOf(tv);
    const int px = std::min(tex.width - 1, static_cast<int>(tu * tex.width));
    const int py = std::min(tex.height - 1, static_cast<int>((1.f - tv) * tex.height));
    for (int k = 0; k < 3; ++k) c[k] *= tex.at(px, py, k) / 255.f;
  }
  if (!scene.colors.empty()) {
    for (int k = 0; k < 3; ++k)
      c[k] *= (w0 * scene.colors[tri[0]][k] + h.u * scene.colors[tri[1]][k] +
               h.v * scene.colors[tri[2]][k]) /
              255.f;
  }
  return c;
}

const std::array<uint8_t, 3> kBackground{0, 0, 0};

// Shades a packet: the lighting of all 16 lanes and then their bytes as plain loops over the
// lanes (no branches, no calls: the compiler vectorises them; sqrt and division are IEEE-exact in
// vector form too, so the bytes are those of the per-pixel rule), between them the surface
// colours lane by lane (the scene's material, texture and vertex-colour lookups). Pixel by pixel,
// the shading cost more than the rays (README "The renderer shades a packet at a time"). A miss
// is kBackground.
void shadePacket(const Scene& scene, const Packet& p, float ambient, uint8_t* pixels,
                 size_t width) {
  const auto& ray = p.rh.ray;
  const auto& hit = p.rh.hit;
  float light[16];
  for (int i = 0; i < 16; ++i) {  // Vec3::norm and Vec3::dot, in their order
    const float nx = hit.Ng_x[i], ny = hit.Ng_y[i], nz = hit.Ng_z[i];
    const float dx = ray.dir_x[i], dy = ray.dir_y[i], dz = ray.dir_z[i];
    const float nn = std::sqrt(nx * nx + ny * ny + nz * nz);
    const float dn = std::sqrt(dx * dx + dy * dy + dz * dz);
    const float cosine = nn > 0 ? std::abs(nx * dx + ny * dy + nz * dz) / (nn * dn) : 1.f;
    light[i] = ambient + (1.f - ambient) * cosine;
  }
  float colour[3][16];
  for (int i = 0; i < 16; ++i) {
    const auto c = p.active[i] && p.hits(i) ? surfaceColour(scene, p.hit(i))
                                            : std::array<float, 3>{0.f, 0.f, 0.f};
    for (int k = 0; k < 3; ++k) colour[k][i] = c[k];
  }
  uint8_t bytes[3][16];
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 16; ++i)
      bytes[k][i] =
          static_cast<uint8_t>(std::clamp(colour[k][i] * light[i] * 255.f + 0.5f, 0.f, 255.f));
  for (int i = 0; i < 16; ++i) {
    if (!p.active[i]) continue;
    uint8_t* pixel = pixels + (p.y(i) * width + p.x(i)) * 3;
    const bool lit = p.hits(i);
    for (int k = 0; k < 3; ++k) pixel[k] = lit ? bytes[k][i] : kBackground[k];
  }
}
}  // namespace

void Renderer::rgbInto(const CameraPose& pose, const core::CameraSpec& camera, core::ImageU8& out,
                       bool serial) const {
  out = core::ImageU8(camera.width, camera.height, 3);
  const float ambient = impl_->options.ambient;
  impl_->tracePackets(
      pose, camera,
      [&, pixels = out.data.data(), width = static_cast<size_t>(out.width)](const Packet& p) {
        shadePacket(scene_, p, ambient, pixels, width);
      },
      serial);
}

void Renderer::depthInto(const CameraPose& pose, const core::DepthSpec& camera, core::ImageF32& out,
                         bool serial) const {
  out = core::ImageF32(camera.width, camera.height, 1);
  const float lo = static_cast<float>(camera.min_depth_m),
              hi = static_cast<float>(camera.max_depth_m);
  impl_->trace(
      pose, camera,
      [&](int x, int y, const Hit& h) { out.at(x, y) = h.prim < 0 ? hi : std::clamp(h.t, lo, hi); },
      serial);
}

core::ImageU8 Renderer::renderRgb(const CameraPose& pose, const core::CameraSpec& camera) const {
  core::ImageU8 out;
  rgbInto(pose, camera, out, /*serial=*/false);
  return out;
}

core::ImageF32 Renderer::renderDepth(const CameraPose& pose, const core::DepthSpec& camera) const {
  core::ImageF32 out;
  depthInto(pose, camera, out, /*serial=*/false);
  return out;
}

SemanticImage Renderer::renderSemantic(const CameraPose& pose,
                                       const core::CameraSpec& camera) const {
  SemanticImage out{core::ImageI32(camera.width, camera.height, 1),
                    core::ImageI32(camera.width, camera.height, 1)};
  impl_->trace(pose, camera, [&](int x, int y, const Hit& h) {
    if (h.prim < 0) return;
    const int obj = scene_.triangle_object[h.prim];
    out.instance.at(x, y) = obj + 1;
    out.category.at(x, y) = scene_.objects[obj].category_id;
  });
  return out;
}

Panorama Renderer::renderPanorama(const Vec3& agent_position, double agent_yaw,
                                  const core::CameraRigConfig& rig, bool with_rgb,
                                  bool with_depth) const {
  Panorama pano;
  const int n = rig.num_views;
  const Vec3 eye = agent_position + Vec3{0.f, static_cast<float>(rig.camera_height_m), 0.f};
  for (int k = 0; k < n; ++k)
    pano.view_yaws.push_back(agent_yaw - core::degToRad(rig.viewBearingDeg(k)));
  if (with_rgb) pano.rgb.resize(n);
  if (with_depth) pano.depth.resize(n);
  // One job per (view, image kind): views are independent, and each job traces serially so
  // the pool is not entered twice.
  const int kinds = (with_rgb ? 1 : 0) + (with_depth ? 1 : 0);
  impl_->pool.parallelFor(n * kinds, [&](int job) {
    const int view = job / std::max(1, kinds);
    const CameraPose pose{eye, pano.view_yaws[view]};
    if (with_rgb && job % kinds == 0)
      rgbInto(pose, rig.rgb, pano.rgb[view], /*serial=*/true);
    else
      depthInto(pose, rig.depth, pano.depth[view], /*serial=*/true);
  });
  return pano;
}

size_t Renderer::castRays(const CameraPose& pose, int frames) const {
  // The rays of a panorama's depth views: `frames` 256 x 256 views 360 / frames degrees apart,
  // one tile row per job, the same packets trace() casts, without the per-pixel work.
  const core::CameraSpec cam{256, 256, 90};
  const int tile_rows = (cam.height + kTile - 1) / kTile;
  std::atomic<size_t> hits{0};
  impl_->pool.parallelFor(frames * tile_rows, [&](int job) {
    const int frame = job / tile_rows;
    const CameraPose view{pose.position, pose.yaw - 2.0 * core::kPi * frame / frames};
    size_t local = 0;
    impl_->traceRow(view, cam, job % tile_rows, [&](const Packet& p) {
      for (int i = 0; i < 16; ++i) local += p.active[i] && p.hits(i);
    });
    hits += local;
  });
  return hits.load();
}

void encodeDepth(core::ImageF32& depth_m, const core::DepthSpec& spec) {
  for (auto& z : depth_m.data) z = spec.encode(z);
}

}  // namespace smartway::sim
