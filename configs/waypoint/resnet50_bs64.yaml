# SmartWay Table III ablation row: resnet50_bs64 (resnet50, cwp fusion, batch 64, occupancy weight 0).
model:
  include: ../model/cwp_resnet50.yaml
  weights: {predictor: ""}  # the head is what this run trains: it starts fresh
  random_init: false      # scripts/ablation.sh --random-init sets it for a run without weights
train:
  train_data: data/waypoints/train.h5
  val_data: data/waypoints/val_unseen.h5
  epochs: 300             # the paper
  batch_size: 64
  lr: 1.0e-6
  weight_decay: 0.01
  occupancy_weight: 0
  occupancy_loss: all
  best_metric: open_pct
