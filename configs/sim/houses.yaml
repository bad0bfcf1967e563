# Procedural houses for the embedded default data (gen_scenes).
house:
  min_rooms: 3
  max_rooms: 8
  room_area_min_m2: 12.0
  room_area_max_m2: 20.0
  min_room_side_m: 2.8
  wall_height_m: 2.6
  door_width_m: 1.0
  extra_door_probability: 0.3
  furniture_min: 3
  furniture_max: 6
navmesh:            # habitat-sim defaults (reference.md section 2)
  cell_size: 0.05
  cell_height: 0.2
  agent_height: 1.5
  agent_radius: 0.1
  agent_max_climb: 0.2
  agent_max_slope_deg: 45
