# SmartWay Table III ablation row: dinov2_bs128 (dinov2_vits14_reg, cwp fusion, batch 128, occupancy weight 0).
model:
  include: ../model/smartway.yaml
  fusion: cwp             # Table III: DINOv2 features through the CWP concat fusion
  weights: {predictor: ""}  # the head is what this run trains: it starts fresh
  random_init: false      # scripts/ablation.sh --random-init sets it for a run without weights
train:
  train_data: data/waypoints/train.h5
  val_data: data/waypoints/val_unseen.h5
  epochs: 300             # the paper
  batch_size: 128
  lr: 1.0e-6
  weight_decay: 0.01
  occupancy_weight: 0
  occupancy_loss: all
  best_metric: open_pct
