#include "sim/navmesh.h"

#include <DetourAlloc.h>
#include <DetourCommon.h>
#include <DetourNavMesh.h>
#include <DetourNavMeshBuilder.h>
#include <DetourNavMeshQuery.h>
#include <Recast.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <string>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"

namespace smartway::sim {
namespace fs = std::filesystem;
using core::InputError;

namespace {
constexpr unsigned short kWalkFlag = 1;  // habitat: 1 = walkable
constexpr int kMaxPath = 2048;
constexpr int kMaxVisited = 256;  // docs/engines.md: smaller buffers corrupt the last entry
constexpr char kMagic[4] = {'S', 'W', 'N', 'M'};
constexpr uint32_t kCacheVersion = 1;

// Recast logs through its context; without this override its warnings vanish. The errors are
// kept so a failed build step can say what Recast reported.
class LoggingContext : public rcContext {
 public:
  std::string errors() const { return errors_.empty() ? "no message from Recast" : errors_; }

 protected:
  void doLog(const rcLogCategory category, const char* msg, const int) override {
    if (category == RC_LOG_ERROR) {
      spdlog::error("recast: {}", msg);
      errors_ += (errors_.empty() ? "" : "; ") + std::string(msg);
    } else if (category == RC_LOG_WARNING) {
      spdlog::warn("recast: {}", msg);
    } else {
      spdlog::debug("recast: {}", msg);
    }
  }

 private:
  std::string errors_;
};

// Detour trusts tile data: it lays its arrays out from the header's counts and follows every
// index in them without a bounds check. A cache file from elsewhere is checked against the
// layout dtCreateNavMeshData writes (one tile, no off-mesh connections) before Detour sees it.
// Returns why it is not such a tile, or "" when it is.
// Long by design (over 80 lines): a linear checklist, one check per field of Detour's tile.
std::string tileDataProblem(const unsigned char* data, size_t size) {
  if (size < sizeof(dtMeshHeader)) return "shorter than a tile header";
  dtMeshHeader h;
  std::memcpy(&h, data, sizeof h);
  if (h.magic != DT_NAVMESH_MAGIC || h.version != DT_NAVMESH_VERSION)
    return "not Detour tile data of version " + std::to_string(DT_NAVMESH_VERSION);
  if (h.x != 0 || h.y != 0 || h.layer != 0 || h.offMeshConCount != 0)
    return "not a single tile without off-mesh links";
  for (const int count : {h.polyCount, h.vertCount, h.maxLinkCount, h.detailMeshCount,
                          h.detailVertCount, h.detailTriCount, h.bvNodeCount})
    if (count < 0) return "a negative count";
  if (h.polyCount == 0 || h.detailMeshCount != h.polyCount)
    return "polygon and detail mesh counts disagree";
  const auto align4 = [](uint64_t n) { return (n + 3) & ~uint64_t(3); };
  const uint64_t offsets[] = {align4(sizeof(dtMeshHeader)),
                              align4(sizeof(float) * 3 * uint64_t(h.vertCount)),
                              align4(sizeof(dtPoly) * uint64_t(h.polyCount)),
                              align4(sizeof(dtLink) * uint64_t(h.maxLinkCount)),
                              align4(sizeof(dtPolyDetail) * uint64_t(h.detailMeshCount)),
                              align4(sizeof(float) * 3 * uint64_t(h.detailVertCount)),
                              align4(4 * uint64_t(h.detailTriCount)),
                              align4(sizeof(dtBVNode) * uint64_t(h.bvNodeCount))};
  uint64_t at[8], total = 0;
  for (int k = 0; k < 8; ++k) {
    at[k] = total;
    total += offsets[k];
  }
  if (total != size)
    return "its counts describe " + std::to_string(total) + " bytes, the file holds " +
           std::to_string(size);
  // Coordinates inside the tile's bounds (within 1 m), and those within 1000 km: Detour's
  // closest-edge search starts at FLT_MAX and dereferences a null edge when every distance is
  // infinite or NaN (found by the navmesh fuzzer).
  for (int axis = 0; axis < 3; ++axis)
    if (!(std::fabs(h.bmin[axis]) <= 1e6f && std::fabs(h.bmax[axis]) <= 1e6f &&
          h.bmin[axis] <= h.bmax[axis]))
      return "tile bounds that are not finite, ordered and within 1000 km";
  for (const int section : {1, 5}) {  // vertices, detail vertices
    const uint64_t count = section == 1 ? h.vertCount : h.detailVertCount;
    for (uint64_t k = 0; k < 3 * count; ++k) {
      float v;
      std::memcpy(&v, data + at[section] + 4 * k, 4);
      if (!(v >= h.bmin[k % 3] - 1.0f && v <= h.bmax[k % 3] + 1.0f))
        return "a vertex outside the tile's bounds";
    }
  }
  const auto* polys = reinterpret_cast<const dtPoly*>(data + at[2]);
  const auto polyAt = [&](int i) {  // copied out: the file's bytes need not be aligned
    dtPoly poly;
    std::memcpy(&poly, polys + i, sizeof poly);
    return poly;
  };
  const auto* details = reinterpret_cast<const dtPolyDetail*>(data + at[4]);
  const unsigned char* tris = data + at[6];
  for (int i = 0; i < h.polyCount; ++i) {
    const dtPoly poly = polyAt(i);
    dtPolyDetail detail;
    std::memcpy(&detail, details + i, sizeof detail);
    if (poly.vertCount < 3 || poly.vertCount > DT_VERTS_PER_POLYGON ||
        poly.getType() != DT_POLYTYPE_GROUND)
      return "polygon " + std::to_string(i) + " is not a ground polygon of 3 to 6 vertices";
    for (int j = 0; j < poly.vertCount; ++j) {
      const bool external = poly.neis[j] & DT_EXT_LINK;
      if (poly.verts[j] >= h.vertCount || (!external && poly.neis[j] > h.polyCount))
        return "polygon " + std::to_string(i) + " names a vertex or neighbour that is not there";
    }
    if (uint64_t(detail.vertBase) + detail.vertCount > uint64_t(h.detailVertCount) ||
        uint64_t(detail.triBase) + detail.triCount > uint64_t(h.detailTriCount))
      return "detail mesh " + std::to_string(i) + " runs past the detail arrays";
    // Triangles of three different vertices that exist, at least one edge flagged as the
    // polygon's boundary: Detour's closest-edge search dereferences a null edge when it finds no
    // edge to start from (found by the navmesh fuzzer).
    bool boundary = false;
    for (unsigned t = 0; t < detail.triCount; ++t) {
      const unsigned char* tri = tris + 4 * (uint64_t(detail.triBase) + t);
      for (int k = 0; k < 3; ++k) {
        if (tri[k] >= poly.vertCount + detail.vertCount || tri[k] == tri[(k + 1) % 3])
          return "detail triangle of polygon " + std::to_string(i) +
                 " names a vertex that is not there, or one twice";
        boundary = boundary || (dtGetDetailTriEdgeFlags(tri[3], k) & DT_DETAIL_EDGE_BOUNDARY);
      }
    }
    if (!boundary) return "polygon " + std::to_string(i) + " has no detail edge on its boundary";
  }
  // Convex polygons (in the ground plane) whose shared edges agree both ways: Detour's raycast
  // walks from polygon to neighbour until the ray ends and loops forever when the adjacency
  // has a cycle it can go round (found by the navmesh fuzzer).
  const auto xz = [&](unsigned short v, int axis) {
    float f;
    std::memcpy(&f, data + at[1] + 4 * (3 * uint64_t(v) + axis), 4);
    return double(f);
  };
  for (int i = 0; i < h.polyCount; ++i) {
    const dtPoly poly = polyAt(i);
    const int n = poly.vertCount;
    bool left = false, right = false;
    for (int j = 0; j < n; ++j) {
      const unsigned short a = poly.verts[j], b = poly.verts[(j + 1) % n],
                           c = poly.verts[(j + 2) % n];
      const double turn = (xz(b, 0) - xz(a, 0)) * (xz(c, 2) - xz(b, 2)) -
                          (xz(b, 2) - xz(a, 2)) * (xz(c, 0) - xz(b, 0));
      left = left || turn > 0;
      right = right || turn < 0;
      if (poly.neis[j] == 0 || (poly.neis[j] & DT_EXT_LINK)) continue;
      const int k = poly.neis[j] - 1;
      const dtPoly other = polyAt(k);
      bool back = false;
      for (int m = 0; m < other.vertCount && !back && k != i; ++m)
        back = other.neis[m] == i + 1 && other.verts[m] == b &&
               other.verts[(m + 1) % other.vertCount] == a;
      if (!back)
        return "polygon " + std::to_string(i) + "'s neighbour " + std::to_string(k) +
               " does not share that edge back";
    }
    if (left && right) return "polygon " + std::to_string(i) + " is not convex";
  }
  const auto* nodes = reinterpret_cast<const dtBVNode*>(data + at[7]);
  for (int n = 0; n < h.bvNodeCount; ++n) {
    int index;
    std::memcpy(&index, reinterpret_cast<const unsigned char*>(nodes + n) + offsetof(dtBVNode, i),
                sizeof index);
    // A leaf names a polygon; an inner node's escape index skips its subtree.
    if (index >= h.polyCount || (index < 0 && (index == std::numeric_limits<int>::min() ||
                                               n + int64_t(-index) > h.bvNodeCount)))
      return "bounding-volume node " + std::to_string(n) + " points outside the tree";
  }
  return "";
}

// Detour's status word as words: the failure and its detail bits.
std::string statusText(dtStatus status) {
  std::string out = dtStatusFailed(status)       ? "failure"
                    : dtStatusInProgress(status) ? "in progress"
                                                 : "success";
  const std::pair<unsigned int, const char*> details[] = {
      {DT_WRONG_MAGIC, "wrong magic"},           {DT_WRONG_VERSION, "wrong version"},
      {DT_OUT_OF_MEMORY, "out of memory"},       {DT_INVALID_PARAM, "invalid parameter"},
      {DT_BUFFER_TOO_SMALL, "buffer too small"}, {DT_OUT_OF_NODES, "out of nodes"},
      {DT_PARTIAL_RESULT, "partial result"}};
  for (const auto& [bit, name] : details)
    if (dtStatusDetail(status, bit)) out += std::string(", ") + name;
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%08x", status);
  return out + " (status " + hex + ")";
}

// A dtNavMeshQuery keeps its search state (node pool, open list) inside the object, so two
// threads must never use one at the same time. The pool lends each concurrent caller its own;
// queries are made on first need and reused, so a steady state allocates nothing.
class QueryPool {
 public:
  static constexpr int kMaxNodes = 65535;

  class Lease {
   public:
    Lease(QueryPool& pool, dtNavMeshQuery* query) : pool_(pool), query_(query) {}
    ~Lease() { pool_.giveBack(query_); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    dtNavMeshQuery* operator->() const { return query_; }

   private:
    QueryPool& pool_;
    dtNavMeshQuery* query_;
  };

  ~QueryPool() { clear(); }
  /// Frees every query; none may be lent out.
  void clear() {
    for (auto* q : all_) dtFreeNavMeshQuery(q);
    all_.clear();
    free_.clear();
  }
  void reset(const dtNavMesh* mesh) { mesh_ = mesh; }

  Lease lend() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        dtNavMeshQuery* q = free_.back();
        free_.pop_back();
        return Lease(*this, q);
      }
    }
    dtNavMeshQuery* q = dtAllocNavMeshQuery();
    if (!q) throw core::EnvironmentError("Detour: cannot allocate a navmesh query (out of memory)");
    const dtStatus st = q->init(mesh_, kMaxNodes);
    if (dtStatusFailed(st)) {
      dtFreeNavMeshQuery(q);
      throw core::EnvironmentError("Detour: cannot initialise a navmesh query: " + statusText(st));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    all_.push_back(q);
    return Lease(*this, q);
  }

 private:
  void giveBack(dtNavMeshQuery* q) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(q);
  }

  const dtNavMesh* mesh_ = nullptr;
  std::mutex mutex_;
  std::vector<dtNavMeshQuery*> free_, all_;
};
using Query = QueryPool::Lease;

template <typename T, void (*Free)(T*)>
struct Owned {
  T* p;
  explicit Owned(T* ptr) : p(ptr) {}
  ~Owned() {
    if (p) Free(p);
  }
  T* operator->() { return p; }
  T& operator*() { return *p; }
};

thread_local std::mt19937_64* g_random = nullptr;
float detourRandom() { return std::uniform_real_distribution<float>(0.f, 1.f)(*g_random); }

inline const float* ptr(const Vec3& v) { return &v.x; }
inline Vec3 vec(const float* f) { return {f[0], f[1], f[2]}; }
}  // namespace

NavMeshConfig NavMeshConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  NavMeshConfig c;
  c.cell_size = s.getDouble("cell_size", c.cell_size, {0.0, 1.0, true});
  c.cell_height = s.getDouble("cell_height", c.cell_height, {0.0, 1.0, true});
  c.agent_height = s.getDouble("agent_height", c.agent_height, Bounds::positive());
  c.agent_radius = s.getDouble("agent_radius", c.agent_radius, Bounds::between(0, 2));
  c.agent_max_climb = s.getDouble("agent_max_climb", c.agent_max_climb, Bounds::between(0, 2));
  c.agent_max_slope_deg =
      s.getDouble("agent_max_slope_deg", c.agent_max_slope_deg, Bounds::between(0, 89.9));
  c.region_min_size = s.getDouble("region_min_size", c.region_min_size, Bounds::atLeast(0));
  c.region_merge_size = s.getDouble("region_merge_size", c.region_merge_size, Bounds::atLeast(0));
  c.edge_max_len = s.getDouble("edge_max_len", c.edge_max_len, Bounds::atLeast(0));
  c.edge_max_error = s.getDouble("edge_max_error", c.edge_max_error, Bounds::atLeast(0));
  c.verts_per_poly = s.getInt("verts_per_poly", c.verts_per_poly, Bounds::between(3, 6));
  c.detail_sample_dist =
      s.getDouble("detail_sample_dist", c.detail_sample_dist, Bounds::atLeast(0));
  c.detail_sample_max_error =
      s.getDouble("detail_sample_max_error", c.detail_sample_max_error, Bounds::atLeast(0));
  return c;
}

struct NavMesh::Impl {
  NavMeshConfig config;
  dtNavMesh* mesh = nullptr;
  mutable QueryPool queries;        // one Detour query per concurrent caller
  dtQueryFilter filter;             // read-only after init: shared by all queries
  std::vector<int> island_of_poly;  // by polygon index in the single tile
  std::vector<double> island_area;
  int main_island = -1;
  Vec3 extents{1.0f, 2.0f, 1.0f};  // snap half extents, metres

  ~Impl() {
    queries.clear();  // the queries point into the mesh: free them first
    if (mesh) dtFreeNavMesh(mesh);
  }

  const dtMeshTile* tile() const { return static_cast<const dtNavMesh*>(mesh)->getTile(0); }

  // Takes ownership of Detour navmesh data (allocated with dtAlloc).
  void init(unsigned char* data, int size) {
    mesh = dtAllocNavMesh();
    if (!mesh) {
      dtFree(data);
      throw core::EnvironmentError("Detour: cannot allocate the navmesh (out of memory)");
    }
    const dtStatus st = mesh->init(data, size, DT_TILE_FREE_DATA);
    if (dtStatusFailed(st)) {
      dtFree(data);
      throw InputError("Detour cannot initialise the navmesh data: " + statusText(st));
    }
    queries.reset(mesh);
    queries.lend();  // fail here, at load time, if Detour cannot make a query at all
    filter.setIncludeFlags(kWalkFlag);
    filter.setExcludeFlags(0);
    disableZeroAreaPolygons();
    computeIslands();
  }

  // habitat-sim's removeZeroAreaPolys (esp/nav/PathFinder.cpp): a polygon whose detail triangles
  // cover less than 1e-5 m^2 is taken off the walkable set (habitat: "when we navigate into a
  // zero area polygon, things crash"), so no query starts, ends or passes there.
  void disableZeroAreaPolygons() {
    const dtMeshTile* t = tile();
    const dtPolyRef base = mesh->getPolyRefBase(t);
    int disabled = 0;
    for (int p = 0; p < t->header->polyCount; ++p) {
      const dtPoly& poly = t->polys[p];
      const dtPolyDetail& detail = t->detailMeshes[p];
      const auto vertex = [&](unsigned char k) {
        return vec(k < poly.vertCount
                       ? &t->verts[poly.verts[k] * 3]
                       : &t->detailVerts[(detail.vertBase + k - poly.vertCount) * 3]);
      };
      double area = 0;
      for (unsigned j = 0; j < detail.triCount; ++j) {
        const unsigned char* tri = &t->detailTris[(detail.triBase + j) * 4];
        const Vec3 a = vertex(tri[0]), b = vertex(tri[1]), c = vertex(tri[2]);
        area += 0.5 * (b - a).cross(c - b).norm();
      }
      if (area < 1e-5 && (poly.flags & kWalkFlag)) {
        mesh->setPolyFlags(base | static_cast<dtPolyRef>(p), 0);
        ++disabled;
      }
    }
    if (disabled > 0) spdlog::debug("navmesh: {} zero-area polygons disabled", disabled);
  }

  // What the query filter lets through (habitat's islands follow the filter too).
  static bool walkable(const dtPoly& poly) {
    return poly.getType() == DT_POLYTYPE_GROUND && (poly.flags & kWalkFlag);
  }

  int polyIndex(dtPolyRef ref) const { return static_cast<int>(mesh->decodePolyIdPoly(ref)); }
  int islandOf(dtPolyRef ref) const { return ref ? island_of_poly[polyIndex(ref)] : -1; }

  void computeIslands() {
    const dtMeshTile* t = tile();
    const int n = t->header->polyCount;
    island_of_poly.assign(n, -1);
    island_area.clear();
    const dtPolyRef base = mesh->getPolyRefBase(t);
    for (int start = 0; start < n; ++start) {
      if (island_of_poly[start] >= 0 || !walkable(t->polys[start])) continue;
      const int id = static_cast<int>(island_area.size());
      island_area.push_back(0.0);
      std::vector<int> stack{start};
      island_of_poly[start] = id;
      while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        const dtPoly& poly = t->polys[p];
        // Horizontal polygon area (fan triangulation).
        const float* v0 = &t->verts[poly.verts[0] * 3];
        for (int k = 2; k < poly.vertCount; ++k) {
          const float* a = &t->verts[poly.verts[k - 1] * 3];
          const float* b = &t->verts[poly.verts[k] * 3];
          island_area[id] +=
              std::abs((a[0] - v0[0]) * (b[2] - v0[2]) - (b[0] - v0[0]) * (a[2] - v0[2])) / 2.0;
        }
        for (unsigned int l = poly.firstLink; l != DT_NULL_LINK; l = t->links[l].next) {
          const dtPolyRef nref = t->links[l].ref;
          if (!nref) continue;
          const int q = static_cast<int>(nref - base);
          if (q >= 0 && q < n && island_of_poly[q] < 0 && walkable(t->polys[q])) {
            island_of_poly[q] = id;
            stack.push_back(q);
          }
        }
      }
    }
    main_island = island_area.empty()
                      ? -1
                      : static_cast<int>(std::max_element(island_area.begin(), island_area.end()) -
                                         island_area.begin());
  }

  // Nearest polygon and point; ref 0 on a miss (Detour returns success with ref 0).
  dtPolyRef nearest(const Query& query, const Vec3& p, Vec3* out, const Vec3& half) const {
    dtPolyRef ref = 0;
    float nearest_pt[3];
    if (dtStatusFailed(query->findNearestPoly(ptr(p), ptr(half), &filter, &ref, nearest_pt)) ||
        !ref)
      return 0;
    if (out) *out = vec(nearest_pt);
    return ref;
  }

  // Surface height under p on poly `ref`; falls back to p.y where Detour cannot tell
  // (points on an outer boundary edge).
  float heightAt(const Query& query, dtPolyRef ref, const Vec3& p) const {
    float h = p.y;
    if (dtStatusFailed(query->getPolyHeight(ref, ptr(p), &h))) return p.y;
    return h;
  }
};

NavMesh::NavMesh(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NavMesh::NavMesh(NavMesh&&) noexcept = default;
NavMesh& NavMesh::operator=(NavMesh&&) noexcept = default;
NavMesh::~NavMesh() = default;

namespace {
// Recast wants voxels where the config has metres (docs/engines.md).
rcConfig recastConfig(const NavMeshConfig& c, const std::vector<float>& verts, int vertex_count) {
  rcConfig cfg{};
  cfg.cs = static_cast<float>(c.cell_size);
  cfg.ch = static_cast<float>(c.cell_height);
  cfg.walkableSlopeAngle = static_cast<float>(c.agent_max_slope_deg);
  cfg.walkableHeight = static_cast<int>(std::ceil(c.agent_height / c.cell_height));
  cfg.walkableClimb = static_cast<int>(std::floor(c.agent_max_climb / c.cell_height));
  cfg.walkableRadius = static_cast<int>(std::ceil(c.agent_radius / c.cell_size));
  cfg.maxEdgeLen = static_cast<int>(c.edge_max_len / c.cell_size);
  cfg.maxSimplificationError = static_cast<float>(c.edge_max_error);
  cfg.minRegionArea = static_cast<int>(c.region_min_size * c.region_min_size);
  cfg.mergeRegionArea = static_cast<int>(c.region_merge_size * c.region_merge_size);
  cfg.maxVertsPerPoly = c.verts_per_poly;
  cfg.detailSampleDist =
      c.detail_sample_dist < 0.9 ? 0.f : static_cast<float>(c.cell_size * c.detail_sample_dist);
  cfg.detailSampleMaxError = static_cast<float>(c.cell_height * c.detail_sample_max_error);
  rcCalcBounds(verts.data(), vertex_count, cfg.bmin, cfg.bmax);
  rcCalcGridSize(cfg.bmin, cfg.bmax, cfg.cs, &cfg.width, &cfg.height);

  return cfg;
}

// The Detour tile of Recast's meshes (dtAlloc'd; the caller owns it).
std::pair<unsigned char*, int> detourTileData(const rcPolyMesh& pmesh,
                                              const rcPolyMeshDetail& dmesh, const rcConfig& cfg,
                                              const NavMeshConfig& c) {
  dtNavMeshCreateParams params{};
  params.verts = pmesh.verts;
  params.vertCount = pmesh.nverts;
  params.polys = pmesh.polys;
  params.polyAreas = pmesh.areas;
  params.polyFlags = pmesh.flags;
  params.polyCount = pmesh.npolys;
  params.nvp = pmesh.nvp;
  params.detailMeshes = dmesh.meshes;
  params.detailVerts = dmesh.verts;
  params.detailVertsCount = dmesh.nverts;
  params.detailTris = dmesh.tris;
  params.detailTriCount = dmesh.ntris;
  // World units here, unlike rcConfig (docs/engines.md).
  params.walkableHeight = static_cast<float>(c.agent_height);
  params.walkableRadius = static_cast<float>(c.agent_radius);
  params.walkableClimb = static_cast<float>(c.agent_max_climb);
  rcVcopy(params.bmin, pmesh.bmin);
  rcVcopy(params.bmax, pmesh.bmax);
  params.cs = cfg.cs;
  params.ch = cfg.ch;
  params.buildBvTree = true;
  unsigned char* data = nullptr;
  int size = 0;
  if (!dtCreateNavMeshData(&params, &data, &size))
    throw core::EnvironmentError(
        "detour: cannot create navmesh data (dtCreateNavMeshData returned false: too many vertices "
        "or polygons for one tile?)");

  return {data, size};
}
}  // namespace

NavMesh NavMesh::build(const Scene& scene, const NavMeshConfig& c) {
  if (scene.triangles.empty()) throw InputError("navmesh: the scene has no triangles");
  LoggingContext ctx;
  std::vector<float> verts;
  verts.reserve(scene.vertices.size() * 3);
  for (const auto& v : scene.vertices) verts.insert(verts.end(), {v.x, v.y, v.z});
  std::vector<int> tris;
  tris.reserve(scene.triangles.size() * 3);
  for (const auto& t : scene.triangles) tris.insert(tris.end(), {int(t[0]), int(t[1]), int(t[2])});
  const int nv = static_cast<int>(scene.vertices.size()),
            nt = static_cast<int>(scene.triangles.size());

  const rcConfig cfg = recastConfig(c, verts, nv);
  Owned<rcHeightfield, rcFreeHeightField> solid(rcAllocHeightfield());
  if (!rcCreateHeightfield(&ctx, *solid, cfg.width, cfg.height, cfg.bmin, cfg.bmax, cfg.cs, cfg.ch))
    throw core::EnvironmentError("recast: cannot create the heightfield: " + ctx.errors());
  std::vector<unsigned char> areas(nt, 0);  // zeroed: rcMarkWalkableTriangles only sets
  rcMarkWalkableTriangles(&ctx, cfg.walkableSlopeAngle, verts.data(), nv, tris.data(), nt,
                          areas.data());
  if (!rcRasterizeTriangles(&ctx, verts.data(), nv, tris.data(), areas.data(), nt, *solid,
                            cfg.walkableClimb))
    throw core::EnvironmentError("recast: rasterisation failed: " + ctx.errors());
  rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *solid);
  rcFilterLedgeSpans(&ctx, cfg.walkableHeight, cfg.walkableClimb, *solid);
  rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *solid);

  Owned<rcCompactHeightfield, rcFreeCompactHeightfield> chf(rcAllocCompactHeightfield());
  if (!rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *solid, *chf))
    throw core::EnvironmentError("recast: cannot build the compact heightfield: " + ctx.errors());
  if (!rcErodeWalkableArea(&ctx, cfg.walkableRadius, *chf))
    throw core::EnvironmentError("recast: erosion failed: " + ctx.errors());
  if (!rcBuildDistanceField(&ctx, *chf))
    throw core::EnvironmentError("recast: distance field failed: " + ctx.errors());
  if (!rcBuildRegions(&ctx, *chf, 0, cfg.minRegionArea, cfg.mergeRegionArea))
    throw core::EnvironmentError("recast: region building failed: " + ctx.errors());
  Owned<rcContourSet, rcFreeContourSet> cset(rcAllocContourSet());
  if (!rcBuildContours(&ctx, *chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *cset))
    throw core::EnvironmentError("recast: contour building failed: " + ctx.errors());
  Owned<rcPolyMesh, rcFreePolyMesh> pmesh(rcAllocPolyMesh());
  if (!rcBuildPolyMesh(&ctx, *cset, cfg.maxVertsPerPoly, *pmesh))
    throw core::EnvironmentError("recast: polygon mesh building failed: " + ctx.errors());
  if (pmesh->npolys == 0)
    throw InputError("navmesh: the scene has no navigable area (no walkable surface with " +
                     std::to_string(c.agent_height) + " m clearance)");
  Owned<rcPolyMeshDetail, rcFreePolyMeshDetail> dmesh(rcAllocPolyMeshDetail());
  if (!rcBuildPolyMeshDetail(&ctx, *pmesh, *chf, cfg.detailSampleDist, cfg.detailSampleMaxError,
                             *dmesh))
    throw core::EnvironmentError("recast: detail mesh building failed: " + ctx.errors());
  // rcBuildPolyMesh leaves flags 0, which Detour's filters never include.
  for (int i = 0; i < pmesh->npolys; ++i) {
    pmesh->flags[i] = pmesh->areas[i] == RC_WALKABLE_AREA ? kWalkFlag : 0;
    pmesh->areas[i] = 0;
  }

  const auto [data, size] = detourTileData(*pmesh, *dmesh, cfg, c);
  auto impl = std::make_unique<Impl>();
  impl->config = c;
  impl->init(data, size);
  return NavMesh(std::move(impl));
}

// Cache layout: magic "SWNM", version, the NavMeshConfig fields, data size, Detour tile data.
namespace {
std::vector<double> configFields(const NavMeshConfig& c) {
  return {c.cell_size,
          c.cell_height,
          c.agent_height,
          c.agent_radius,
          c.agent_max_climb,
          c.agent_max_slope_deg,
          c.region_min_size,
          c.region_merge_size,
          c.edge_max_len,
          c.edge_max_error,
          static_cast<double>(c.verts_per_poly),
          c.detail_sample_dist,
          c.detail_sample_max_error};
}

// habitat-sim's .navmesh file (esp/nav/PathFinder.cpp, saveNavMesh / loadNavMesh), the one MP3D's
// habitat download keeps beside each <scan>.glb: Detour's tile-set layout, little-endian.
//   {int32 magic 'MSET', int32 version, int32 tile count, dtNavMeshParams}
//   version 2 only: NavMeshSettings, 13 floats in configFields' order and 3 bools (56 bytes)
//   per tile: {dtTileRef ref, int32 data size}, then the tile's bytes
// habitat-sim builds one tile (the solo-mesh path of its PathFinder::build); MP3D's files are
// version 1 (habitat-sim 0.1.x), version 2 comes from habitat-sim 0.2.5 and later.
constexpr int32_t kHabitatMagic = 'M' << 24 | 'S' << 16 | 'E' << 8 | 'T';
struct HabitatSettings {
  float fields[13];
  unsigned char filters[4];  // three bools and the padding; this loader does not read them
};
static_assert(sizeof(dtNavMeshParams) == 28 && sizeof(HabitatSettings) == 56 &&
                  sizeof(dtTileRef) == 4,
              "habitat-sim's .navmesh layout assumes 32-bit Detour references");

// The build settings a version-1 habitat file does not hold: what its tile header keeps (cell
// size, agent height, radius and climb), habitat's defaults (ours) for the rest.
std::vector<double> fieldsFromTile(const unsigned char* tile) {
  dtMeshHeader h;
  std::memcpy(&h, tile, sizeof h);
  NavMeshConfig c;
  if (h.bvQuantFactor > 0) c.cell_size = 1.0 / h.bvQuantFactor;
  c.agent_height = h.walkableHeight;
  c.agent_radius = h.walkableRadius;
  c.agent_max_climb = h.walkableClimb;
  return configFields(c);
}
}  // namespace

void NavMesh::save(const fs::path& path) const {
  const dtMeshTile* t = impl_->tile();
  std::string out(kMagic, 4);
  out.append(reinterpret_cast<const char*>(&kCacheVersion), 4);
  const auto fields = configFields(impl_->config);
  const uint32_t nfields = static_cast<uint32_t>(fields.size());
  out.append(reinterpret_cast<const char*>(&nfields), 4);
  out.append(reinterpret_cast<const char*>(fields.data()), fields.size() * sizeof(double));
  const uint32_t size = static_cast<uint32_t>(t->dataSize);
  out.append(reinterpret_cast<const char*>(&size), 4);
  out.append(reinterpret_cast<const char*>(t->data), size);
  core::writeFileAtomic(path, out);
}

namespace {
NavMeshConfig configOfFields(const std::vector<double>& f) {
  NavMeshConfig c;
  c.cell_size = f[0];
  c.cell_height = f[1];
  c.agent_height = f[2];
  c.agent_radius = f[3];
  c.agent_max_climb = f[4];
  c.agent_max_slope_deg = f[5];
  c.region_min_size = f[6];
  c.region_merge_size = f[7];
  c.edge_max_len = f[8];
  c.edge_max_error = f[9];
  c.verts_per_poly = static_cast<int>(f[10]);
  c.detail_sample_dist = f[11];
  c.detail_sample_max_error = f[12];
  return c;
}

// A navmesh file's header, ours or habitat-sim's: the build settings it records (in
// configFields' order; empty for a habitat version-1 file) and where its Detour tile lies.
struct NavMeshFileHeader {
  std::vector<double> fields;
  size_t tile_at = 0;
  uint32_t tile_size = 0;
};

class HeaderReader {
 public:
  HeaderReader(const std::string& bytes, const fs::path& path) : bytes_(bytes), path_(path) {}
  InputError fail(const std::string& why) const {
    return InputError("corrupt navmesh file " + path_.string() + ": " + why);
  }
  void take(void* dst, size_t n) {
    if (pos_ + n > bytes_.size()) throw fail("truncated");
    std::memcpy(dst, bytes_.data() + pos_, n);
    pos_ += n;
  }
  size_t position() const { return pos_; }

 private:
  const std::string& bytes_;
  const fs::path& path_;
  size_t pos_ = 0;
};

NavMeshFileHeader readCacheHeader(HeaderReader& in) {
  char magic[4];
  in.take(magic, 4);
  if (std::memcmp(magic, kMagic, 4) != 0)
    throw in.fail("neither a SmartWay navmesh cache nor a habitat-sim .navmesh file");
  uint32_t version = 0, nfields = 0;
  in.take(&version, 4);
  if (version != kCacheVersion)
    throw in.fail("cache version " + std::to_string(version) + " is not " +
                  std::to_string(kCacheVersion));
  in.take(&nfields, 4);
  if (nfields != configFields({}).size()) throw in.fail("unexpected config block");
  NavMeshFileHeader h;
  h.fields.resize(nfields);
  in.take(h.fields.data(), nfields * sizeof(double));
  in.take(&h.tile_size, 4);
  h.tile_at = in.position();
  return h;
}

NavMeshFileHeader readHabitatHeader(HeaderReader& in) {
  int32_t magic = 0, version = 0, tiles = 0;
  dtNavMeshParams params;  // what dtNavMesh::init derives from a single tile anyway
  in.take(&magic, 4);
  in.take(&version, 4);
  in.take(&tiles, 4);
  in.take(&params, sizeof params);
  if (version != 1 && version != 2)
    throw in.fail("habitat-sim navmesh version " + std::to_string(version) + " (1 and 2 are read)");
  if (tiles != 1)
    throw in.fail("a habitat-sim navmesh of " + std::to_string(tiles) +
                  " tiles; habitat-sim builds one, and one is what this toolkit reads");
  NavMeshFileHeader h;
  if (version == 2) {
    HabitatSettings settings;
    in.take(&settings, sizeof settings);
    h.fields.assign(std::begin(settings.fields), std::end(settings.fields));
  }
  dtTileRef ref = 0;
  int32_t size = 0;
  in.take(&ref, sizeof ref);
  in.take(&size, 4);
  if (ref == 0 || size <= 0) throw in.fail("an empty tile");
  h.tile_size = static_cast<uint32_t>(size);
  h.tile_at = in.position();
  return h;
}
}  // namespace

NavMesh NavMesh::load(const fs::path& path) {
  const std::string bytes = core::readFile(path);
  HeaderReader in(bytes, path);
  int32_t magic = 0;
  if (bytes.size() >= 4) std::memcpy(&magic, bytes.data(), 4);
  NavMeshFileHeader h = magic == kHabitatMagic ? readHabitatHeader(in) : readCacheHeader(in);
  if (h.tile_at + h.tile_size != bytes.size()) throw in.fail("data size does not match the file");
  const auto* tile = reinterpret_cast<const unsigned char*>(bytes.data()) + h.tile_at;
  if (const std::string problem = tileDataProblem(tile, h.tile_size); !problem.empty())
    throw in.fail("its Detour tile: " + problem);
  if (h.fields.empty()) h.fields = fieldsFromTile(tile);
  // The build settings it was made with, in their units (metres, degrees, cells): finite and
  // within what NavMeshConfig allows.
  for (const double v : h.fields)
    if (!(v >= 0 && v <= 1e6)) throw in.fail("a build setting that is not a number from 0 to 1e6");
  if (h.fields[10] != std::floor(h.fields[10]) || h.fields[10] < 3 || h.fields[10] > 6)
    throw in.fail("verts_per_poly is not 3 to 6");
  auto* data = static_cast<unsigned char*>(dtAlloc(h.tile_size, DT_ALLOC_PERM));
  std::memcpy(data, tile, h.tile_size);
  auto impl = std::make_unique<Impl>();
  impl->config = configOfFields(h.fields);
  try {
    impl->init(data, static_cast<int>(h.tile_size));
  } catch (const InputError&) {
    throw in.fail("Detour rejected the tile data");
  }
  return NavMesh(std::move(impl));
}

fs::path navMeshFileOf(const fs::path& mesh_path) {
  return fs::path(mesh_path).replace_extension(".navmesh");
}

std::string navMeshOrigin(const fs::path& file) {
  return fs::exists(file) ? file.string() : "built";
}

void checkNavMeshFile(const fs::path& file, const std::string& scene) {
  if (!fs::exists(file)) return;
  try {
    NavMesh::load(file);
  } catch (const InputError& e) {
    throw InputError("the navmesh of scene " + scene + " is unreadable (" + e.what() +
                     "): replace it, or move it away to build one from the mesh");
  }
}

NavMesh sceneNavMesh(const Scene& scene, const fs::path& mesh_path, const NavMeshConfig& config) {
  const fs::path file = navMeshFileOf(mesh_path);
  if (!fs::exists(file)) {
    // Said once per scene: a user with MP3D may have left habitat's file behind.
    spdlog::warn(
        "navmesh of {}: no {} beside it, built from the mesh (agent radius {} m, height {} m, "
        "climb {} m); habitat's own file (MP3D's download has one per scan) gives habitat's "
        "exact geodesics and collisions",
        mesh_path.string(), file.filename().string(), config.agent_radius, config.agent_height,
        config.agent_max_climb);
    return NavMesh::build(scene, config);
  }
  spdlog::debug("navmesh of {}: {}", mesh_path.string(), file.string());
  return NavMesh::load(file);
}

const NavMeshConfig& NavMesh::config() const { return impl_->config; }
int NavMesh::polygonCount() const { return impl_->tile()->header->polyCount; }
int NavMesh::islandCount() const { return static_cast<int>(impl_->island_area.size()); }
int NavMesh::mainIsland() const { return impl_->main_island; }
Vec3 NavMesh::snapHalfExtents() const { return impl_->extents; }

double NavMesh::area(bool main_island_only) const {
  if (main_island_only)
    return impl_->main_island < 0 ? 0.0 : impl_->island_area[impl_->main_island];
  double total = 0;
  for (double a : impl_->island_area) total += a;
  return total;
}

Bounds3 NavMesh::bounds() const {
  Bounds3 b;
  const dtMeshTile* t = impl_->tile();
  for (int i = 0; i < t->header->vertCount; ++i) b.extend(vec(&t->verts[i * 3]));
  return b;
}

std::optional<Vec3> NavMesh::snap(const Vec3& point) const {
  const Query query = impl_->queries.lend();
  Vec3 out;
  if (!impl_->nearest(query, point, &out, impl_->extents)) return std::nullopt;
  return out;
}

bool NavMesh::isNavigable(const Vec3& point, double max_y_delta) const {
  const Query query = impl_->queries.lend();
  Vec3 out;
  const dtPolyRef ref =
      impl_->nearest(query, point, &out, {0.05f, static_cast<float>(max_y_delta), 0.05f});
  if (!ref) return false;
  return (out - point).horizontalNorm() < 0.01f && std::abs(out.y - point.y) <= max_y_delta;
}

int NavMesh::islandOf(const Vec3& point) const {
  const Query query = impl_->queries.lend();
  return impl_->islandOf(impl_->nearest(query, point, nullptr, impl_->extents));
}

Vec3 NavMesh::randomPoint(std::mt19937_64& rng, int island) const {
  const int want = island < 0 ? impl_->main_island : island;
  const Query query = impl_->queries.lend();
  // Detour takes a plain function pointer; the generator it draws from is this thread's.
  g_random = &rng;
  dtStatus last = DT_SUCCESS;
  // findRandomPoint samples every island by area and fails now and then: retry on ours.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    dtPolyRef ref = 0;
    float pt[3];
    last = query->findRandomPoint(&impl_->filter, detourRandom, &ref, pt);
    if (dtStatusFailed(last) || !ref) continue;
    if (impl_->islandOf(ref) == want) {
      g_random = nullptr;
      return vec(pt);
    }
  }
  g_random = nullptr;
  throw std::runtime_error("navmesh: no random point found on island " + std::to_string(want) +
                           " in 1000 tries (last Detour status: " + statusText(last) + ")");
}

std::vector<Vec3> NavMesh::shortestPath(const Vec3& a, const Vec3& b) const {
  const Query query = impl_->queries.lend();
  Vec3 sa, sb;
  const dtPolyRef ra = impl_->nearest(query, a, &sa, impl_->extents),
                  rb = impl_->nearest(query, b, &sb, impl_->extents);
  if (!ra || !rb) return {};
  if (impl_->islandOf(ra) != impl_->islandOf(rb)) return {};
  std::vector<dtPolyRef> path(kMaxPath);
  int npath = 0;
  const dtStatus st =
      query->findPath(ra, rb, ptr(sa), ptr(sb), &impl_->filter, path.data(), &npath, kMaxPath);
  // Anything but plain success (e.g. PARTIAL to the nearest reachable point) is unreachable.
  if (st != DT_SUCCESS || npath == 0 || path[npath - 1] != rb) return {};
  std::vector<float> straight(kMaxPath * 3);
  int nstraight = 0;
  if (dtStatusFailed(query->findStraightPath(ptr(sa), ptr(sb), path.data(), npath, straight.data(),
                                             nullptr, nullptr, &nstraight, kMaxPath)))
    return {};
  std::vector<Vec3> out;
  for (int i = 0; i < nstraight; ++i) out.push_back(vec(&straight[i * 3]));
  return out;
}

double NavMesh::geodesicDistance(const Vec3& a, const Vec3& b) const {
  const auto path = shortestPath(a, b);
  if (path.empty()) return std::numeric_limits<double>::infinity();
  double length = 0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

bool NavMesh::visible(const Vec3& a, const Vec3& b) const {
  const Query query = impl_->queries.lend();
  Vec3 sa;
  const dtPolyRef ra = impl_->nearest(query, a, &sa, impl_->extents);
  if (!ra) return false;
  float t = 0, normal[3];
  std::vector<dtPolyRef> path(kMaxPath);
  int npath = 0;
  if (dtStatusFailed(query->raycast(ra, ptr(sa), ptr(b), &impl_->filter, &t, normal, path.data(),
                                    &npath, kMaxPath)))
    return false;
  return t >= 1.0f;  // FLT_MAX: the segment never leaves the mesh
}

StepResult NavMesh::tryStep(const Vec3& start, const Vec3& end, bool allow_sliding) const {
  const Query query = impl_->queries.lend();
  Vec3 s;
  const dtPolyRef ref = impl_->nearest(query, start, &s, impl_->extents);
  // habitat-sim's tryStep (esp/nav/PathFinder.cpp): no step when the start or the end is near no
  // polygon, or when the end's nearest polygon is on another island (a bed or table top beside
  // the agent): the agent stays where it is, which counts as a collision.
  if (!ref) return {start, true};
  const int island = impl_->islandOf(ref);
  if (impl_->islandOf(impl_->nearest(query, end, nullptr, impl_->extents)) != island)
    return {start, true};
  s.y = start.y;  // keep the agent's own height; Detour works on the horizontal plane
  Vec3 target = end;
  if (!allow_sliding) {
    // Stop where the straight segment leaves the mesh (a wall), a hair before it.
    float t = 0, normal[3];
    std::vector<dtPolyRef> path(kMaxPath);
    int npath = 0;
    if (dtStatusSucceed(query->raycast(ref, ptr(s), ptr(end), &impl_->filter, &t, normal,
                                       path.data(), &npath, kMaxPath)) &&
        t < 1.0f) {
      const Vec3 delta = end - s;
      const float len = delta.horizontalNorm();
      const float back = len > 0 ? std::min(t, 1e-3f / len) : 0.f;
      target = s + delta * (t - back);
    }
  }
  float result[3];
  dtPolyRef visited[kMaxVisited];
  int nvisited = 0;
  if (dtStatusFailed(query->moveAlongSurface(ref, ptr(s), ptr(target), &impl_->filter, result,
                                             visited, &nvisited, kMaxVisited)) ||
      nvisited == 0)
    return {start, true};
  Vec3 moved = vec(result);
  // moveAlongSurface does not project y onto the surface.
  moved.y = impl_->heightAt(query, visited[nvisited - 1], moved);
  // habitat's guard against infinitely thin walls: an end whose nearest polygon is on another
  // island than the start's is nudged 0.1 mm towards the centre of the polygon it reached.
  if (impl_->islandOf(impl_->nearest(query, moved, nullptr, impl_->extents)) != island) {
    const dtMeshTile* tile = nullptr;
    const dtPoly* poly = nullptr;
    impl_->mesh->getTileAndPolyByRefUnsafe(visited[nvisited - 1], &tile, &poly);
    float centre[3];
    dtCalcPolyCenter(centre, poly->verts, poly->vertCount, tile->verts);
    const Vec3 towards = vec(centre) - moved;
    if (const float length = towards.norm(); length > 0) moved = moved + towards * (1e-4f / length);
  }
  // habitat: a step the navmesh shortened is a collision.
  const Vec3 want = end - start, got = moved - start;
  const bool collided = got.dot(got) + 1e-5f < want.dot(want);
  return {moved, collided};
}

}  // namespace smartway::sim
