#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// HouseGenerator: procedural multi-room homes, the embedded default data of the toolkit.
//
// From a seed: a rectangular footprint split (binary space partition) into 3 to 8 rooms of
// named types, walls with doorways along a spanning tree of the room adjacency (so every room
// is reachable) plus a few extra doors, and furniture from a catalogue placed against walls
// (or, for tables, in the middle) without blocking the doorways. Each object has a category,
// a distinct colour and a room label; floors carry a procedural texture. Same seed, same house.
//
// The layout is checked on a 2D grid as it is furnished: a piece that would cut a room's
// doorways apart, or leave less than `min_free_fraction` of the room free, is not placed.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::sim {

struct HouseGeneratorConfig {
  int min_rooms = 3;               ///< [1, 12]
  int max_rooms = 8;               ///< [min_rooms, 12]
  double room_area_min_m2 = 12.0;  ///< average room area drawn in [min, max], m^2
  double room_area_max_m2 = 20.0;
  double min_room_side_m = 2.8;         ///< no room narrower than this, metres, >= door_width + 1
  double wall_height_m = 2.6;           ///< metres, (agent height, 5]
  double wall_thickness_m = 0.1;        ///< metres, (0, 0.5]
  double door_width_m = 1.0;            ///< clear doorway width, metres, [0.6, 2]
  double extra_door_probability = 0.3;  ///< chance of a door on an adjacency beyond the tree
  int furniture_min = 3;                ///< pieces attempted per room, [0, 12]
  int furniture_max = 6;
  double min_free_fraction = 0.4;  ///< share of a room's floor left free of furniture, [0, 0.9]
  double clearance_m = 0.2;        ///< obstacle inflation for the walkability check, metres
  bool ceiling = true;             ///< close the house with a downward-facing ceiling

  static HouseGeneratorConfig fromConfig(const core::ConfigSection& section);
};

struct HouseRoom {
  std::string name;  ///< "kitchen_2"
  std::string type;  ///< bedroom, kitchen, living_room, bathroom, hallway, office, dining_room
  float min_x, min_z, max_x, max_z;  ///< floor rectangle inside the wall centre lines, metres
  Vec3 navigable_point;              ///< a free floor point connected to the room's doors
};

struct HouseDoor {
  int room_a, room_b;
  Vec3 center;   ///< on the floor, in the wall
  bool along_x;  ///< the wall runs along x (the door is crossed moving in z)
  float width;
};

struct HouseObject {
  std::string name, category, room;
  Vec3 min, max;  ///< axis-aligned bounds
};

struct House {
  std::string name;
  uint64_t seed = 0;
  Scene scene;
  std::vector<HouseRoom> rooms;
  std::vector<HouseDoor> doors;
  std::vector<HouseObject> objects;

  /// The JSON sidecar: rooms, doors, objects with their boxes.
  std::string sidecarJson() const;
};

/// Thread safety: generate() is const and keeps no state; call it from any thread.
class HouseGenerator {
 public:
  explicit HouseGenerator(HouseGeneratorConfig config = {});
  House generate(uint64_t seed, const std::string& name) const;
  const HouseGeneratorConfig& config() const { return config_; }

 private:
  HouseGeneratorConfig config_;
};

/// Room types the generator uses.
const std::vector<std::string>& roomTypes();

class NavMesh;

/// The file stem of the house made from `seed`: "house_000042".
std::string houseName(uint64_t seed);

/// Writes DIR/<house.name>.glb, .json (sidecar) and .navmesh, each atomically, the navmesh last:
/// its presence means the house is complete (houseFilesComplete).
void writeHouseFiles(const std::filesystem::path& dir, const House& house, const NavMesh& navmesh);
bool houseFilesComplete(const std::filesystem::path& dir, const std::string& name);

}  // namespace smartway::sim
