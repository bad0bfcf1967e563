# Smoke config for train_waypoint: depth-only head on random frozen encoders, 2 epochs, on the
# smoke dataset of configs/smoke/build_waypoint_data.yaml. The chain, from the project root (the
# test tests/smoke/shipped_configs_test.cpp runs every "Run:" line of configs/smoke verbatim):
# Run: build/bin/build_waypoint_data --config configs/smoke/build_waypoint_data.yaml --out runs/smoke_data
# Run: build/bin/train_waypoint --config configs/smoke/train_waypoint.yaml --out runs/smoke_train
# Run: build/bin/eval_waypoint --checkpoint runs/smoke_train/checkpoints/best.pt --data runs/smoke_data/val_unseen.h5 --vis 2 --out runs/smoke_eval
# Run: build/bin/export_torchscript --checkpoint runs/smoke_train/checkpoints/best.pt --out runs/smoke_export/predictor.pt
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
