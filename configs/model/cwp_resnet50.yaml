# CWP / RecBERT waypoint predictor: ResNet-50 RGB + DD-PPO depth, concat-MLP fusion.
rgb_encoder: resnet50
fusion: cwp
weights:
  rgb: checkpoints/resnet50_imagenet.pt        # scripts/export_weights.py of torchvision's resnet50
  depth: checkpoints/ddppo_gibson_2plus.pt     # ... of DD-PPO gibson-2plus-resnet50.pth
  predictor: checkpoints/cwp_predictor.pt      # ... of a WZ / DC {'predictor': {'state_dict'}} file
random_init: false
precision: {rgb: fp32, depth: fp32, head: fp32}
nms: {max_waypoints: 5, row_window: 5, column_window: 7, min_score: 0.0, cwp_compat: false}
