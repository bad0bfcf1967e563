# The demo's waypoint model: learns in minutes on 2 CPU cores. Depth-only head (ETPNav) on a
# frozen, randomly initialised DD-PPO encoder (no pretrained weights on a fresh machine; random
# ResNets start with identity residual blocks, see model/encoders.h).
# Tuned on the demo data (runs/demo, 226 train samples):
# - occupancy weight 20 over the blocked cells: with CWP's MSE normalisation (summed / B / 120)
#   the paper's 0.5 x mean-over-cells BCE moves a blocked logit by ~0.01, too little to steer the
#   NMS picks; 20 x mean-over-blocked moves it by ~0.6 and lifted %Open from ~65 % to 80-90 %.
# - lr 3e-4 (>= 5e-4 collapses to a flat heatmap), batch 16, no dropout (slows learning on ~200
#   samples); the metrics level off after ~10 epochs.
threads: 0
model:
  include: ../model/etpnav_depth_only.yaml
  weights: {depth: "", predictor: ""}   # random frozen DD-PPO encoder, fresh head
  random_init: true
  dropout: false
train:
  train_data: runs/demo/waypoints/train.h5
  val_data: runs/demo/waypoints/val_seen.h5   # choose best.pt on held-out viewpoints of the train houses
  epochs: 24
  batch_size: 16
  lr: 3.0e-4
  weight_decay: 0.01
  occupancy_weight: 20.0
  occupancy_loss: blocked
  checkpoint_every: 8
  best_metric: open_pct
