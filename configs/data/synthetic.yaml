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
  spacing_m: 1.3        # 3.7 ground-truth waypoints per viewpoint, mean degree 3.6 (MP3D: about 3.6)
  max_edge_m: 3.25
  max_viewpoints: 200   # no cap in these houses (about 37 viewpoints each)
targets:
  cwp_compat: false     # true reproduces WZ's column-10 quirk
  occupancy_min_height_m: 0.1
  occupancy_max_height_m: 1.5
seed: 0
