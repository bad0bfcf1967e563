# The embedded default waypoint dataset: procedural houses, R2R habitat cameras.
camera:
  include: ../camera/r2r_habitat.yaml
house:                # HouseGeneratorConfig (defaults: 3 to 8 rooms)
  min_rooms: 3
  max_rooms: 8
procedural:
  train: {count: 24, seed: 0}
  val_unseen: {count: 6, seed: 100000}
val_seen_fraction: 0.1
graph:
  spacing_m: 2.0        # MP3D-like viewpoint spacing
  max_edge_m: 3.25
  max_viewpoints: 60
targets:
  cwp_compat: false     # true reproduces WZ's column-10 quirk
  occupancy_min_height_m: 0.1
  occupancy_max_height_m: 1.5
seed: 0
