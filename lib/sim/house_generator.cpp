#include "sim/house_generator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <queue>
#include <random>

#include "core/atomic_file.h"
#include "core/config.h"
#include "sim/glb_writer.h"
#include "sim/navmesh.h"

namespace smartway::sim {
namespace {

using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int uniformInt(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

struct Rect {
  double x0, z0, x1, z1;
  double w() const { return x1 - x0; }
  double d() const { return z1 - z0; }
  double area() const { return w() * d(); }
};

struct Box {
  Vec3 lo, hi;
};

bool overlaps2d(const Box& a, const Box& b, float margin) {
  return a.lo.x < b.hi.x + margin && b.lo.x < a.hi.x + margin && a.lo.z < b.hi.z + margin &&
         b.lo.z < a.hi.z + margin;
}

// ---- Appearance -------------------------------------------------------------------------------

using Rgb = std::array<float, 3>;

Rgb jitter(Rng& rng, Rgb c, double amount) {
  for (auto& v : c)
    v = static_cast<float>(std::clamp(v + uniform(rng, -amount, amount), 0.05, 0.95));
  return c;
}

core::ImageU8 woodTexture(Rng& rng) {
  core::ImageU8 img(64, 64, 3);
  const Rgb base = jitter(rng, {0.62f, 0.45f, 0.28f}, 0.06);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const int plank = x / 16;
      const double grain = 0.06 * std::sin(y * 0.6 + plank * 2.1) + ((x % 16 == 0) ? -0.18 : 0.0) +
                           0.04 * ((plank * 7 + y / 32) % 3);
      for (int c = 0; c < 3; ++c)
        img.at(x, y, c) = static_cast<uint8_t>(std::clamp((base[c] + grain) * 255.0, 0.0, 255.0));
    }
  return img;
}

core::ImageU8 tileTexture(Rng& rng) {
  core::ImageU8 img(64, 64, 3);
  const Rgb base = jitter(rng, {0.85f, 0.85f, 0.82f}, 0.05);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool grout = (x % 32) < 2 || (y % 32) < 2;
      const bool alt = ((x / 32) + (y / 32)) % 2;
      for (int c = 0; c < 3; ++c)
        img.at(x, y, c) = static_cast<uint8_t>(
            std::clamp((grout ? 0.45 : base[c] - (alt ? 0.08 : 0.0)) * 255.0, 0.0, 255.0));
    }
  return img;
}

// ---- Furniture catalogue ----------------------------------------------------------------------
// Parts are boxes in a local frame: x along the wall (0..width), y up, z out from the wall
// (0..depth). `center` pieces stand in the middle of the room.

struct Part {
  double x0, y0, z0, x1, y1, z1;  // as fractions of (width, 1 m, depth) for x/z; metres for y
  int colour;                     // 0 = main colour, 1 = accent
};

struct CatalogueItem {
  std::string category;
  double width_min, width_max, depth_min, depth_max;
  Rgb colour, accent;
  bool center;
  std::vector<Part> parts;
};

// Long by design (over 80 lines): a table, one row per furniture item.
const std::vector<CatalogueItem>& catalogue() {
  static const std::vector<CatalogueItem> items = {
      {"bed",
       1.4,
       1.8,
       1.9,
       2.1,
       {0.55f, 0.38f, 0.25f},
       {0.80f, 0.82f, 0.90f},
       false,
       {{0, 0, 0, 1, 0.30, 1, 0},
        {0.02, 0.30, 0.02, 0.98, 0.50, 0.98, 1},
        {0, 0, 0, 1, 1.0, 0.05, 0}}},
      {"sofa",
       1.6,
       2.2,
       0.8,
       0.95,
       {0.30f, 0.40f, 0.60f},
       {0.25f, 0.33f, 0.50f},
       false,
       {{0, 0, 0, 1, 0.42, 1, 0},
        {0, 0.42, 0, 1, 0.85, 0.25, 1},
        {0, 0.42, 0, 0.1, 0.62, 1, 1},
        {0.9, 0.42, 0, 1, 0.62, 1, 1}}},
      {"armchair",
       0.8,
       0.9,
       0.8,
       0.9,
       {0.60f, 0.30f, 0.30f},
       {0.50f, 0.24f, 0.24f},
       false,
       {{0, 0, 0, 1, 0.42, 1, 0},
        {0, 0.42, 0, 1, 0.85, 0.25, 1},
        {0, 0.42, 0, 0.15, 0.62, 1, 1},
        {0.85, 0.42, 0, 1, 0.62, 1, 1}}},
      {"table",
       1.2,
       1.6,
       0.8,
       0.9,
       {0.50f, 0.34f, 0.20f},
       {0.42f, 0.28f, 0.16f},
       true,
       {{0, 0.72, 0, 1, 0.76, 1, 0},
        {0.02, 0, 0.04, 0.07, 0.72, 0.12, 1},
        {0.93, 0, 0.04, 0.98, 0.72, 0.12, 1},
        {0.02, 0, 0.88, 0.07, 0.72, 0.96, 1},
        {0.93, 0, 0.88, 0.98, 0.72, 0.96, 1}}},
      {"desk",
       1.1,
       1.4,
       0.6,
       0.7,
       {0.75f, 0.72f, 0.65f},
       {0.35f, 0.35f, 0.38f},
       false,
       {{0, 0.72, 0, 1, 0.75, 1, 0}, {0, 0, 0, 0.05, 0.72, 1, 1}, {0.95, 0, 0, 1, 0.72, 1, 1}}},
      {"chair",
       0.45,
       0.5,
       0.45,
       0.5,
       {0.35f, 0.25f, 0.18f},
       {0.70f, 0.20f, 0.20f},
       false,
       {{0, 0.42, 0, 1, 0.47, 1, 1},
        {0, 0.47, 0, 1, 0.95, 0.12, 0},
        {0, 0, 0, 0.12, 0.42, 0.12, 0},
        {0.88, 0, 0, 1, 0.42, 0.12, 0},
        {0, 0, 0.88, 0.12, 0.42, 1, 0},
        {0.88, 0, 0.88, 1, 0.42, 1, 0}}},
      {"fridge",
       0.7,
       0.8,
       0.65,
       0.7,
       {0.88f, 0.88f, 0.90f},
       {0.50f, 0.50f, 0.52f},
       false,
       {{0, 0, 0, 1, 1.80, 1, 0}, {0.85, 0.9, 0.98, 0.9, 1.4, 1.04, 1}}},
      {"stove",
       0.6,
       0.7,
       0.6,
       0.65,
       {0.25f, 0.25f, 0.27f},
       {0.08f, 0.08f, 0.08f},
       false,
       {{0, 0, 0, 1, 0.88, 1, 0}, {0.05, 0.88, 0.05, 0.95, 0.92, 0.95, 1}}},
      {"sink",
       0.6,
       0.9,
       0.5,
       0.6,
       {0.92f, 0.92f, 0.95f},
       {0.45f, 0.55f, 0.60f},
       false,
       {{0, 0, 0, 1, 0.80, 1, 1}, {0.1, 0.80, 0.1, 0.9, 0.90, 0.9, 0}}},
      {"counter",
       1.2,
       2.0,
       0.6,
       0.65,
       {0.80f, 0.78f, 0.72f},
       {0.40f, 0.30f, 0.22f},
       false,
       {{0, 0, 0, 1, 0.86, 1, 1}, {0, 0.86, 0, 1, 0.91, 1, 0}}},
      {"toilet",
       0.4,
       0.45,
       0.65,
       0.7,
       {0.95f, 0.95f, 0.96f},
       {0.85f, 0.85f, 0.88f},
       false,
       {{0.05, 0, 0.25, 0.95, 0.42, 1, 0}, {0, 0, 0, 1, 0.80, 0.25, 1}}},
      {"bathtub",
       1.5,
       1.7,
       0.7,
       0.8,
       {0.93f, 0.94f, 0.96f},
       {0.60f, 0.75f, 0.85f},
       false,
       {{0, 0, 0, 1, 0.55, 1, 0}, {0.06, 0.45, 0.08, 0.94, 0.56, 0.92, 1}}},
      {"tv",
       1.0,
       1.4,
       0.4,
       0.45,
       {0.30f, 0.22f, 0.15f},
       {0.05f, 0.05f, 0.07f},
       false,
       {{0, 0, 0, 1, 0.50, 1, 0}, {0.05, 0.50, 0.3, 0.95, 1.15, 0.45, 1}}},
      {"bookshelf",
       0.8,
       1.2,
       0.3,
       0.4,
       {0.45f, 0.30f, 0.18f},
       {0.70f, 0.25f, 0.20f},
       false,
       {{0, 0, 0, 1, 1.9, 1, 0},
        {0.05, 0.4, 0.9, 0.95, 0.7, 1.02, 1},
        {0.05, 1.0, 0.9, 0.95, 1.3, 1.02, 1}}},
      {"plant",
       0.4,
       0.5,
       0.4,
       0.5,
       {0.20f, 0.55f, 0.22f},
       {0.55f, 0.30f, 0.20f},
       false,
       {{0.2, 0, 0.2, 0.8, 0.35, 0.8, 1}, {0, 0.35, 0, 1, 1.05, 1, 0}}},
      {"lamp",
       0.35,
       0.4,
       0.35,
       0.4,
       {0.95f, 0.90f, 0.65f},
       {0.25f, 0.25f, 0.25f},
       false,
       {{0, 0, 0, 1, 0.03, 1, 1},
        {0.45, 0.03, 0.45, 0.55, 1.35, 0.55, 1},
        {0, 1.35, 0, 1, 1.65, 1, 0}}},
      {"wardrobe",
       1.0,
       1.5,
       0.55,
       0.6,
       {0.60f, 0.45f, 0.32f},
       {0.30f, 0.22f, 0.15f},
       false,
       {{0, 0, 0, 1, 2.0, 1, 0}, {0.49, 0.1, 0.98, 0.51, 1.9, 1.02, 1}}},
      {"nightstand",
       0.4,
       0.5,
       0.4,
       0.45,
       {0.52f, 0.36f, 0.22f},
       {0.85f, 0.80f, 0.60f},
       false,
       {{0, 0, 0, 1, 0.55, 1, 0}}},
      {"cabinet",
       0.8,
       1.2,
       0.4,
       0.5,
       {0.68f, 0.66f, 0.60f},
       {0.30f, 0.30f, 0.30f},
       false,
       {{0, 0, 0, 1, 0.9, 1, 0}, {0.1, 0.7, 0.98, 0.9, 0.75, 1.02, 1}}},
  };
  return items;
}

const CatalogueItem& item(const std::string& category) {
  for (const auto& it : catalogue())
    if (it.category == category) return it;
  throw std::logic_error("no catalogue item " + category);
}

struct RoomRecipe {
  std::vector<std::string> required, optional;
};

const std::map<std::string, RoomRecipe>& recipes() {
  static const std::map<std::string, RoomRecipe> r = {
      {"bedroom", {{"bed"}, {"nightstand", "wardrobe", "lamp", "plant", "desk", "chair"}}},
      {"kitchen", {{"fridge", "stove", "sink"}, {"counter", "table", "plant", "cabinet"}}},
      {"living_room", {{"sofa", "tv"}, {"armchair", "table", "bookshelf", "plant", "lamp"}}},
      {"bathroom", {{"toilet", "sink"}, {"bathtub", "cabinet", "plant"}}},
      {"hallway", {{}, {"plant", "cabinet", "lamp"}}},
      {"office", {{"desk", "chair"}, {"bookshelf", "plant", "lamp", "cabinet", "armchair"}}},
      {"dining_room", {{"table", "chair", "chair"}, {"cabinet", "plant", "lamp", "chair"}}},
  };
  return r;
}

// ---- Walkability grid ------------------------------------------------------------------------

struct RoomGrid {
  static constexpr double kCell = 0.1;
  Rect rect;
  int nx, nz;
  std::vector<uint8_t> blocked;

  explicit RoomGrid(const Rect& r) : rect(r) {
    nx = std::max(1, static_cast<int>(std::floor(r.w() / kCell)));
    nz = std::max(1, static_cast<int>(std::floor(r.d() / kCell)));
    blocked.assign(static_cast<size_t>(nx) * nz, 0);
  }
  Vec3 centerOf(int i, int k) const {
    return {static_cast<float>(rect.x0 + (i + 0.5) * kCell), 0.f,
            static_cast<float>(rect.z0 + (k + 0.5) * kCell)};
  }
  void block(const Box& b, double inflate) {
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        const Vec3 c = centerOf(i, k);
        if (c.x > b.lo.x - inflate && c.x < b.hi.x + inflate && c.z > b.lo.z - inflate &&
            c.z < b.hi.z + inflate)
          blocked[static_cast<size_t>(k) * nx + i] = 1;
      }
  }
  int cellOf(const Vec3& p) const {
    const int i = std::clamp(static_cast<int>((p.x - rect.x0) / kCell), 0, nx - 1);
    const int k = std::clamp(static_cast<int>((p.z - rect.z0) / kCell), 0, nz - 1);
    return k * nx + i;
  }
  // Labels 4-connected free components; returns the label per cell (-1 blocked).
  std::vector<int> components() const {
    std::vector<int> label(blocked.size(), -1);
    int next = 0;
    for (size_t s = 0; s < blocked.size(); ++s) {
      if (blocked[s] || label[s] >= 0) continue;
      std::queue<size_t> q;
      q.push(s);
      label[s] = next;
      while (!q.empty()) {
        const size_t c = q.front();
        q.pop();
        const int i = static_cast<int>(c % nx), k = static_cast<int>(c / nx);
        const int di[4] = {1, -1, 0, 0}, dk[4] = {0, 0, 1, -1};
        for (int n = 0; n < 4; ++n) {
          const int ii = i + di[n], kk = k + dk[n];
          if (ii < 0 || kk < 0 || ii >= nx || kk >= nz) continue;
          const size_t nc = static_cast<size_t>(kk) * nx + ii;
          if (!blocked[nc] && label[nc] < 0) {
            label[nc] = next;
            q.push(nc);
          }
        }
      }
      ++next;
    }
    return label;
  }
};

}  // namespace

const std::vector<std::string>& roomTypes() {
  static const std::vector<std::string> t = {"bedroom", "kitchen", "living_room", "bathroom",
                                             "hallway", "office",  "dining_room"};
  return t;
}

HouseGeneratorConfig HouseGeneratorConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  HouseGeneratorConfig c;
  c.min_rooms = s.getInt("min_rooms", c.min_rooms, Bounds::between(1, 12));
  c.max_rooms = s.getInt("max_rooms", c.max_rooms, Bounds::between(c.min_rooms, 12));
  c.room_area_min_m2 = s.getDouble("room_area_min_m2", c.room_area_min_m2, Bounds::between(6, 100));
  c.room_area_max_m2 =
      s.getDouble("room_area_max_m2", c.room_area_max_m2, Bounds::between(c.room_area_min_m2, 200));
  c.door_width_m = s.getDouble("door_width_m", c.door_width_m, Bounds::between(0.6, 2.0));
  c.min_room_side_m =
      s.getDouble("min_room_side_m", c.min_room_side_m, Bounds::between(c.door_width_m + 1.0, 10));
  c.wall_height_m = s.getDouble("wall_height_m", c.wall_height_m, {1.5, 5.0, true});
  c.wall_thickness_m = s.getDouble("wall_thickness_m", c.wall_thickness_m, {0.0, 0.5, true});
  c.extra_door_probability =
      s.getDouble("extra_door_probability", c.extra_door_probability, Bounds::between(0, 1));
  c.furniture_min = s.getInt("furniture_min", c.furniture_min, Bounds::between(0, 12));
  c.furniture_max =
      s.getInt("furniture_max", c.furniture_max, Bounds::between(c.furniture_min, 12));
  c.min_free_fraction =
      s.getDouble("min_free_fraction", c.min_free_fraction, Bounds::between(0, 0.9));
  c.clearance_m = s.getDouble("clearance_m", c.clearance_m, Bounds::between(0, 1));
  c.ceiling = s.getBool("ceiling", c.ceiling);
  return c;
}

HouseGenerator::HouseGenerator(HouseGeneratorConfig config) : config_(std::move(config)) {}

namespace {

struct Builder {
  const HouseGeneratorConfig& cfg;
  Rng rng;
  House house;
  std::vector<Rect> rects;
  struct Split {
    bool vertical;  // wall along z at x = coord
    double coord, from, to;
  };
  std::vector<Split> splits;
  std::map<std::string, int> counters;

  std::string nextName(const std::string& base) {
    return base + "_" + std::to_string(counters[base]++);
  }

  void partition(int n_rooms) {
    const double area = n_rooms * uniform(rng, cfg.room_area_min_m2, cfg.room_area_max_m2);
    const double aspect = uniform(rng, 1.0, 1.6);
    // A footprint too tight for n rooms of the minimum side grows until the split succeeds.
    for (double grow = 1.0; grow < 4.0; grow *= 1.1) {
      splits.clear();
      tryPartition(n_rooms, area * grow, aspect);
      if (static_cast<int>(rects.size()) == n_rooms) return;
    }
  }

  void tryPartition(int n_rooms, double area, double aspect) {
    double w = std::sqrt(area * aspect), d = area / w;
    w = std::max(w, cfg.min_room_side_m);
    d = std::max(d, cfg.min_room_side_m);
    rects = {{-w / 2, -d / 2, w / 2, d / 2}};
    const double min_side = cfg.min_room_side_m;
    while (static_cast<int>(rects.size()) < n_rooms) {
      // Split the largest room that still can be split.
      std::vector<size_t> order(rects.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(),
                [&](size_t a, size_t b) { return rects[a].area() > rects[b].area(); });
      bool split = false;
      for (size_t idx : order) {
        const Rect r = rects[idx];
        const bool vertical = r.w() >= r.d();  // split across the longer side
        const double len = vertical ? r.w() : r.d();
        if (len < 2 * min_side) continue;
        const double lo = std::max(0.35, min_side / len), hi = std::min(0.65, 1 - min_side / len);
        const double f = lo < hi ? uniform(rng, lo, hi) : 0.5;
        Rect a = r, b = r;
        if (vertical) {
          const double x = r.x0 + f * r.w();
          a.x1 = b.x0 = x;
          splits.push_back({true, x, r.z0, r.z1});
        } else {
          const double z = r.z0 + f * r.d();
          a.z1 = b.z0 = z;
          splits.push_back({false, z, r.x0, r.x1});
        }
        rects[idx] = a;
        rects.push_back(b);
        split = true;
        break;
      }
      if (!split) break;
    }
  }

  void assignTypes() {
    std::vector<size_t> by_area(rects.size());
    std::iota(by_area.begin(), by_area.end(), 0);
    std::sort(by_area.begin(), by_area.end(),
              [&](size_t a, size_t b) { return rects[a].area() > rects[b].area(); });
    std::vector<std::string> types(rects.size());
    std::vector<std::string> pool = {"kitchen", "bedroom", "office", "dining_room",
                                     "hallway", "bedroom", "office"};
    std::shuffle(pool.begin() + 1, pool.end(), rng);  // a kitchen in every house with 3+ rooms
    for (size_t rank = 0; rank < by_area.size(); ++rank) {
      std::string t;
      if (rank == 0)
        t = "living_room";
      else if (rank == by_area.size() - 1 && by_area.size() >= 3)
        t = "bathroom";
      else
        t = pool[(rank - 1) % pool.size()];
      types[by_area[rank]] = t;
    }
    for (size_t i = 0; i < rects.size(); ++i) {
      const Rect& r = rects[i];
      house.rooms.push_back({nextName(types[i]),
                             types[i],
                             static_cast<float>(r.x0),
                             static_cast<float>(r.z0),
                             static_cast<float>(r.x1),
                             static_cast<float>(r.z1),
                             {}});
    }
  }

  struct Adjacency {
    int a, b;
    bool vertical;  // shared wall along z (at x = coord)
    double coord, from, to;
  };

  std::vector<Adjacency> adjacencies() const {
    std::vector<Adjacency> out;
    const double need = cfg.door_width_m + 0.4;
    for (size_t i = 0; i < rects.size(); ++i)
      for (size_t j = i + 1; j < rects.size(); ++j) {
        const Rect &a = rects[i], &b = rects[j];
        auto tryEdge = [&](bool vertical, double ca, double cb, double a0, double a1, double b0,
                           double b1) {
          if (std::abs(ca - cb) > 1e-6) return;
          const double from = std::max(a0, b0), to = std::min(a1, b1);
          if (to - from >= need)
            out.push_back({static_cast<int>(i), static_cast<int>(j), vertical, ca, from, to});
        };
        tryEdge(true, a.x1, b.x0, a.z0, a.z1, b.z0, b.z1);
        tryEdge(true, b.x1, a.x0, a.z0, a.z1, b.z0, b.z1);
        tryEdge(false, a.z1, b.z0, a.x0, a.x1, b.x0, b.x1);
        tryEdge(false, b.z1, a.z0, a.x0, a.x1, b.x0, b.x1);
      }
    return out;
  }

  void placeDoors() {
    auto adj = adjacencies();
    std::shuffle(adj.begin(), adj.end(), rng);
    std::vector<int> parent(rects.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::function<int(int)> find = [&](int x) {
      return parent[x] == x ? x : parent[x] = find(parent[x]);
    };
    for (const auto& e : adj) {
      const int ra = find(e.a), rb = find(e.b);
      const bool tree = ra != rb;
      if (!tree && uniform(rng, 0, 1) >= cfg.extra_door_probability) continue;
      if (tree) parent[ra] = rb;
      const double slack = (e.to - e.from - cfg.door_width_m - 0.4) / 2;
      const double mid = (e.from + e.to) / 2 + (slack > 0 ? uniform(rng, -slack, slack) : 0.0);
      HouseDoor door;
      door.room_a = e.a;
      door.room_b = e.b;
      door.width = static_cast<float>(cfg.door_width_m);
      door.along_x = !e.vertical;
      door.center = e.vertical ? Vec3{static_cast<float>(e.coord), 0.f, static_cast<float>(mid)}
                               : Vec3{static_cast<float>(mid), 0.f, static_cast<float>(e.coord)};
      house.doors.push_back(door);
    }
  }

  int material(const std::string& name, Rgb colour, int texture = -1) {
    Material m;
    m.name = name;
    m.base_color = colour;
    m.texture = texture;
    return house.scene.addMaterial(m);
  }

  void addStructure() {
    Scene& scene = house.scene;
    const int wood = static_cast<int>(scene.textures.size());
    scene.textures.push_back(woodTexture(rng));
    scene.textures.push_back(tileTexture(rng));
    const float h = static_cast<float>(cfg.wall_height_m),
                t = static_cast<float>(cfg.wall_thickness_m) / 2;
    // Floors: one textured quad per room (1 m texture repeat), facing up.
    for (auto& room : house.rooms) {
      const bool tiled = room.type == "kitchen" || room.type == "bathroom";
      const int mat = material("floor_" + room.name, {1.f, 1.f, 1.f}, wood + (tiled ? 1 : 0));
      const std::vector<Vec3> v = {{room.min_x, 0, room.min_z},
                                   {room.max_x, 0, room.min_z},
                                   {room.max_x, 0, room.max_z},
                                   {room.min_x, 0, room.max_z}};
      std::vector<std::array<float, 2>> uv;
      for (const auto& p : v) uv.push_back({p.x, p.z});
      const int obj =
          scene.addObject({nextName("floor"), "floor", categoryIdOf("floor"), room.name}, v,
                          {{0, 2, 1}, {0, 3, 2}}, mat, uv);
      house.objects.push_back({scene.objects[obj].name, "floor", room.name, v[0], v[2]});
    }
    // Walls: the outer boundary and every split line, cut open at doors.
    const int wall_mat = material("wall", jitter(rng, {0.86f, 0.84f, 0.78f}, 0.05));
    const int wall_obj =
        scene.addObject({nextName("wall"), "wall", categoryIdOf("wall"), ""}, {}, {}, wall_mat);
    auto wallSegment = [&](bool vertical, double coord, double from, double to) {
      std::vector<std::pair<double, double>> gaps;
      for (const auto& d : house.doors) {
        if (vertical == d.along_x) continue;
        const double dc = vertical ? d.center.x : d.center.z,
                     dp = vertical ? d.center.z : d.center.x;
        if (std::abs(dc - coord) < 1e-5 && dp > from && dp < to)
          gaps.push_back({dp - d.width / 2, dp + d.width / 2});
      }
      std::sort(gaps.begin(), gaps.end());
      double cursor = from - (vertical ? 0 : t);
      auto emit = [&](double a, double b) {
        if (b - a < 1e-3) return;
        const float c = static_cast<float>(coord), fa = static_cast<float>(a),
                    fb = static_cast<float>(b);
        if (vertical)
          scene.addBox(wall_obj, {c - t, 0, fa}, {c + t, h, fb}, wall_mat);
        else
          scene.addBox(wall_obj, {fa, 0, c - t}, {fb, h, c + t}, wall_mat);
      };
      for (const auto& g : gaps) {
        emit(cursor, g.first);
        cursor = g.second;
      }
      emit(cursor, to + (vertical ? 0 : t));
    };
    const Rect& all = rects.empty()
                          ? Rect{0, 0, 0, 0}
                          : Rect{std::min_element(rects.begin(), rects.end(),
                                                  [](auto& a, auto& b) { return a.x0 < b.x0; })
                                     ->x0,
                                 std::min_element(rects.begin(), rects.end(),
                                                  [](auto& a, auto& b) { return a.z0 < b.z0; })
                                     ->z0,
                                 std::max_element(rects.begin(), rects.end(),
                                                  [](auto& a, auto& b) { return a.x1 < b.x1; })
                                     ->x1,
                                 std::max_element(rects.begin(), rects.end(), [](auto& a, auto& b) {
                                   return a.z1 < b.z1;
                                 })->z1};
    wallSegment(true, all.x0, all.z0 - t, all.z1 + t);
    wallSegment(true, all.x1, all.z0 - t, all.z1 + t);
    wallSegment(false, all.z0, all.x0, all.x1);
    wallSegment(false, all.z1, all.x0, all.x1);
    for (const auto& s : splits) wallSegment(s.vertical, s.coord, s.from, s.to);
    house.objects.push_back({scene.objects[wall_obj].name,
                             "wall",
                             "",
                             {static_cast<float>(all.x0) - t, 0, static_cast<float>(all.z0) - t},
                             {static_cast<float>(all.x1) + t, h, static_cast<float>(all.z1) + t}});
    if (cfg.ceiling) {
      const int mat = material("ceiling", {0.95f, 0.95f, 0.95f});
      const float x0 = static_cast<float>(all.x0) - t, x1 = static_cast<float>(all.x1) + t;
      const float z0 = static_cast<float>(all.z0) - t, z1 = static_cast<float>(all.z1) + t;
      const int obj = scene.addObject({nextName("ceiling"), "ceiling", categoryIdOf("ceiling"), ""},
                                      {{x0, h, z0}, {x1, h, z0}, {x1, h, z1}, {x0, h, z1}},
                                      {{0, 1, 2}, {0, 2, 3}}, mat);  // faces down
      house.objects.push_back({scene.objects[obj].name, "ceiling", "", {x0, h, z0}, {x1, h, z1}});
    }
  }

  // Door approach zones inside room r (kept free of furniture).
  std::vector<Box> doorZones(int r) const {
    std::vector<Box> zones;
    for (const auto& d : house.doors) {
      if (d.room_a != r && d.room_b != r) continue;
      const float half = d.width / 2 + 0.15f, depth = 1.1f;
      if (d.along_x)
        zones.push_back({{d.center.x - half, 0, d.center.z - depth},
                         {d.center.x + half, 2, d.center.z + depth}});
      else
        zones.push_back({{d.center.x - depth, 0, d.center.z - half},
                         {d.center.x + depth, 2, d.center.z + half}});
    }
    return zones;
  }

  // Checks that the room stays walkable with `placed` furniture: every door zone in one free
  // component and enough free floor. Returns the component's label array when it holds.
  bool walkable(int r, const std::vector<Box>& placed, Vec3* anchor) const {
    const Rect& rect = rects[r];
    const double t = cfg.wall_thickness_m / 2;
    RoomGrid grid({rect.x0 + t, rect.z0 + t, rect.x1 - t, rect.z1 - t});
    for (const auto& b : placed) grid.block(b, cfg.clearance_m);
    // The wall itself is an obstacle for the agent: inflate the border.
    const int border = static_cast<int>(std::ceil(cfg.clearance_m / RoomGrid::kCell));
    for (int k = 0; k < grid.nz; ++k)
      for (int i = 0; i < grid.nx; ++i)
        if (i < border || k < border || i >= grid.nx - border || k >= grid.nz - border)
          grid.blocked[static_cast<size_t>(k) * grid.nx + i] = 1;
    const auto label = grid.components();
    int target = -1;
    for (const auto& d : house.doors) {
      if (d.room_a != r && d.room_b != r) continue;
      // The cell a step inside the room from the door's centre.
      Vec3 p = d.center;
      const Rect& rr = rect;
      if (d.along_x)
        p.z += (std::abs(d.center.z - rr.z0) < 1e-4 ? 1 : -1) *
               static_cast<float>(cfg.clearance_m + t + 0.15);
      else
        p.x += (std::abs(d.center.x - rr.x0) < 1e-4 ? 1 : -1) *
               static_cast<float>(cfg.clearance_m + t + 0.15);
      const int l = label[grid.cellOf(p)];
      if (l < 0 || (target >= 0 && l != target)) return false;
      target = l;
    }
    if (target < 0) {  // a room without doors (a one-room house): its largest component
      std::map<int, int> sizes;
      for (int l : label)
        if (l >= 0) ++sizes[l];
      if (sizes.empty()) return false;
      target = std::max_element(sizes.begin(), sizes.end(), [](auto& a, auto& b) {
                 return a.second < b.second;
               })->first;
    }
    const size_t free = std::count(label.begin(), label.end(), target);
    if (free < cfg.min_free_fraction * label.size()) return false;
    if (anchor) {  // the free cell of the component nearest the room centre
      const Vec3 c{static_cast<float>((rect.x0 + rect.x1) / 2), 0.f,
                   static_cast<float>((rect.z0 + rect.z1) / 2)};
      float best = 1e30f;
      for (size_t cell = 0; cell < label.size(); ++cell) {
        if (label[cell] != target) continue;
        const Vec3 p =
            grid.centerOf(static_cast<int>(cell % grid.nx), static_cast<int>(cell / grid.nx));
        const float dd = (p - c).horizontalNorm();
        if (dd < best) {
          best = dd;
          *anchor = p;
        }
      }
    }
    return true;
  }

  // Candidate placement of `it` in room r; parts as world boxes.
  std::vector<Box> candidate(const CatalogueItem& it, const Rect& inner, double width,
                             double depth) {
    int side;  // 0: wall at z0, 1: at z1, 2: at x0, 3: at x1, 4: centre
    double along_lo, along_hi;
    if (it.center) {
      side = 4;
    } else {
      side = uniformInt(rng, 0, 3);
    }
    const bool along_x = side <= 1 || (side == 4 && inner.w() >= inner.d());
    const double span = along_x ? inner.w() : inner.d();
    if (span < width || (along_x ? inner.d() : inner.w()) < depth) return {};
    if (side == 4) {
      along_lo = (along_x ? inner.x0 : inner.z0) + (span - width) / 2 + uniform(rng, -0.2, 0.2);
    } else {
      along_lo = (along_x ? inner.x0 : inner.z0) + uniform(rng, 0, span - width);
    }
    along_hi = along_lo + width;
    std::vector<Box> boxes;
    for (const auto& p : it.parts) {
      const double a0 = along_lo + p.x0 * width, a1 = along_lo + p.x1 * width;
      double d0 = p.z0 * depth, d1 = p.z1 * depth;
      double c0, c1;  // world coordinates on the depth axis
      switch (side) {
        case 0:
          c0 = inner.z0 + d0;
          c1 = inner.z0 + d1;
          break;
        case 1:
          c0 = inner.z1 - d1;
          c1 = inner.z1 - d0;
          break;
        case 2:
          c0 = inner.x0 + d0;
          c1 = inner.x0 + d1;
          break;
        case 3:
          c0 = inner.x1 - d1;
          c1 = inner.x1 - d0;
          break;
        default: {
          const double mid = along_x ? (inner.z0 + inner.z1) / 2 : (inner.x0 + inner.x1) / 2;
          c0 = mid - depth / 2 + d0;
          c1 = mid - depth / 2 + d1;
        }
      }
      const float y0 = static_cast<float>(p.y0), y1 = static_cast<float>(p.y1);
      if (along_x)
        boxes.push_back({{static_cast<float>(a0), y0, static_cast<float>(c0)},
                         {static_cast<float>(a1), y1, static_cast<float>(c1)}});
      else
        boxes.push_back({{static_cast<float>(c0), y0, static_cast<float>(a0)},
                         {static_cast<float>(c1), y1, static_cast<float>(a1)}});
    }
    (void)along_hi;
    return boxes;
  }

  void furnish() {
    Scene& scene = house.scene;
    const double t = cfg.wall_thickness_m / 2;
    for (size_t r = 0; r < rects.size(); ++r) {
      HouseRoom& room = house.rooms[r];
      const Rect inner{rects[r].x0 + t, rects[r].z0 + t, rects[r].x1 - t, rects[r].z1 - t};
      const RoomRecipe& recipe = recipes().at(room.type);
      std::vector<std::string> wanted = recipe.required;
      const int extra = std::max(0, uniformInt(rng, cfg.furniture_min, cfg.furniture_max) -
                                        static_cast<int>(wanted.size()));
      std::vector<std::string> optional = recipe.optional;
      std::shuffle(optional.begin(), optional.end(), rng);
      for (int i = 0; i < extra && i < static_cast<int>(optional.size()); ++i)
        wanted.push_back(optional[i]);
      if (cfg.furniture_max == 0) wanted.clear();

      const auto zones = doorZones(static_cast<int>(r));
      std::vector<Box> footprints;  // placed furniture, for overlap and walkability
      for (const auto& category : wanted) {
        const CatalogueItem& it = item(category);
        for (int attempt = 0; attempt < 40; ++attempt) {
          const double width = uniform(rng, it.width_min, it.width_max);
          const double depth = uniform(rng, it.depth_min, it.depth_max);
          auto parts = candidate(it, inner, width, depth);
          if (parts.empty()) continue;
          Box foot = parts[0];
          for (const auto& b : parts) {
            foot.lo = {std::min(foot.lo.x, b.lo.x), 0, std::min(foot.lo.z, b.lo.z)};
            foot.hi = {std::max(foot.hi.x, b.hi.x), std::max(foot.hi.y, b.hi.y),
                       std::max(foot.hi.z, b.hi.z)};
          }
          bool clash = false;
          for (const auto& f : footprints) clash = clash || overlaps2d(foot, f, 0.05f);
          for (const auto& z : zones) clash = clash || overlaps2d(foot, z, 0.0f);
          if (clash) continue;
          footprints.push_back(foot);
          if (!walkable(static_cast<int>(r), footprints, nullptr)) {
            footprints.pop_back();
            continue;
          }
          const Rgb main = jitter(rng, it.colour, 0.08), accent = jitter(rng, it.accent, 0.06);
          const std::string name = nextName(category);
          const int mat_main = material(name, main),
                    mat_accent = material(name + "_accent", accent);
          const int obj = scene.addObject({name, category, categoryIdOf(category), room.name}, {},
                                          {}, mat_main);
          for (size_t p = 0; p < parts.size(); ++p)
            scene.addBox(obj, parts[p].lo, parts[p].hi,
                         it.parts[p].colour == 0 ? mat_main : mat_accent);
          house.objects.push_back({name, category, room.name, foot.lo, foot.hi});
          break;
        }
      }
      Vec3 anchor{static_cast<float>((inner.x0 + inner.x1) / 2), 0.f,
                  static_cast<float>((inner.z0 + inner.z1) / 2)};
      walkable(static_cast<int>(r), footprints, &anchor);
      room.navigable_point = anchor;
    }
  }
};

}  // namespace

House HouseGenerator::generate(uint64_t seed, const std::string& name) const {
  Builder b{config_, Rng(seed), {}, {}, {}, {}};
  b.house.name = name;
  b.house.seed = seed;
  b.partition(uniformInt(b.rng, config_.min_rooms, config_.max_rooms));
  b.assignTypes();
  b.placeDoors();
  b.addStructure();
  b.furnish();
  return std::move(b.house);
}

std::string House::sidecarJson() const {
  nlohmann::json j;
  j["name"] = name;
  j["seed"] = seed;
  j["up_axis"] = "y";
  auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  for (const auto& r : rooms)
    j["rooms"].push_back({{"name", r.name},
                          {"type", r.type},
                          {"min", {r.min_x, r.min_z}},
                          {"max", {r.max_x, r.max_z}},
                          {"navigable_point", vec(r.navigable_point)}});
  for (const auto& d : doors)
    j["doors"].push_back({{"rooms", {rooms[d.room_a].name, rooms[d.room_b].name}},
                          {"center", vec(d.center)},
                          {"width", d.width},
                          {"wall_along_x", d.along_x}});
  for (const auto& o : objects)
    j["objects"].push_back({{"name", o.name},
                            {"category", o.category},
                            {"room", o.room},
                            {"min", vec(o.min)},
                            {"max", vec(o.max)}});
  return j.dump(2) + "\n";
}

std::string houseName(uint64_t seed) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "house_%06llu", static_cast<unsigned long long>(seed));
  return buf;
}

void writeHouseFiles(const std::filesystem::path& dir, const House& house, const NavMesh& navmesh) {
  const std::filesystem::path glb = dir / (house.name + ".glb");
  writeGlb(glb, house.scene);
  core::writeFileAtomic(dir / (house.name + ".json"), house.sidecarJson());
  navmesh.save(navMeshFileOf(glb));  // last: its presence marks the house complete
}

bool houseFilesComplete(const std::filesystem::path& dir, const std::string& name) {
  return std::filesystem::exists(navMeshFileOf(dir / (name + ".glb")));
}

}  // namespace smartway::sim
