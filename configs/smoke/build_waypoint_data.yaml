# Smoke config for build_waypoint_data: two small houses, tiny RGB, few viewpoints. Depth stays at
# the 256 x 256 the DD-PPO encoder needs for its 4 x 4 grid (train_waypoint refuses other sizes).
# Run: build/bin/build_waypoint_data --config configs/smoke/build_waypoint_data.yaml --out runs/smoke_data
threads: 2
camera:
  include: ../camera/r2r_habitat.yaml
  rgb: {width: 32, height: 32}
  depth: {width: 256, height: 256}
house: {min_rooms: 3, max_rooms: 3}
procedural:
  train: {count: 1, seed: 1}
  val_unseen: {count: 1, seed: 500}
val_seen_fraction: 0.2
graph: {max_viewpoints: 12}
