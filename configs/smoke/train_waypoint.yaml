# Smoke config for train_waypoint: depth-only head on random frozen encoders, 2 epochs.
# Expects the smoke dataset: build_waypoint_data --config configs/smoke/build_waypoint_data.yaml --out runs/smoke_data
threads: 2
model:
  include: ../model/etpnav_depth_only.yaml
  random_init: true
  weights: {depth: "", predictor: ""}
train:
  train_data: runs/smoke_data/train.h5
  val_data: runs/smoke_data/val_unseen.h5
  epochs: 2
  batch_size: 4
  lr: 1.0e-4
