# SmartWay Table III ablation row: resnet50_bs64 (resnet50, cwp fusion, batch 64, occupancy weight 0).
model:
  rgb_encoder: resnet50
  fusion: cwp
  weights:
    rgb: checkpoints/resnet50_imagenet.pt
    depth: checkpoints/ddppo_gibson_2plus.pt
  random_init: false      # scripts/ablation.sh --random-init sets it for a run without weights
  nms: {max_waypoints: 5}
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
