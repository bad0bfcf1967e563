# The demo's waypoint model: learns in minutes on 2 CPU cores. Depth-only head (ETPNav) on a
# frozen, randomly initialised DD-PPO encoder (no pretrained weights on a fresh machine).
# Tuned on the demo data: lr >= 5e-4 collapses to a flat heatmap, dropout slows learning on
# ~200 samples, and the blocked-cells occupancy loss (weight 1) raised %Open the most.
threads: 0
model:
  rgb_encoder: none
  fusion: depth_only
  random_init: true
  dropout: false
  nms: {max_waypoints: 5}
train:
  train_data: runs/demo/waypoints/train.h5
  val_data: runs/demo/waypoints/val_unseen.h5
  epochs: 60
  batch_size: 16
  lr: 3.0e-4
  weight_decay: 0.01
  occupancy_weight: 1.0
  occupancy_loss: blocked
  checkpoint_every: 10
  best_metric: open_pct
