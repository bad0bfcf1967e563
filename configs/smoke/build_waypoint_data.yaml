# Smoke config for build_waypoint_data: two small houses, tiny images, few viewpoints.
threads: 2
camera:
  include: ../camera/r2r_habitat.yaml
  rgb: {width: 32, height: 32}
  depth: {width: 32, height: 32}
house: {min_rooms: 3, max_rooms: 3}
procedural:
  train: {count: 1, seed: 1}
  val_unseen: {count: 1, seed: 500}
val_seen_fraction: 0.2
graph: {max_viewpoints: 12}
