# The demo's waypoint model: learns in minutes on 2 CPU cores. Depth-only head (ETPNav) on a
# frozen, randomly initialised DD-PPO encoder (no pretrained weights on a fresh machine).
threads: 0
model:
  rgb_encoder: none
  fusion: depth_only
  random_init: true
  nms: {max_waypoints: 5}
train:
  train_data: runs/demo/waypoints/train.h5
  val_data: runs/demo/waypoints/val_unseen.h5
  epochs: 40
  batch_size: 32
  lr: 2.0e-4
  weight_decay: 0.01
  occupancy_weight: 0.5
  occupancy_loss: all
  checkpoint_every: 10
  best_metric: open_pct
