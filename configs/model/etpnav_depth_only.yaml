# ETPNav's depth-only waypoint predictor.
rgb_encoder: none
fusion: depth_only
weights:
  depth: checkpoints/ddppo_gibson_2plus.pt
  predictor: checkpoints/etpnav_predictor.pt
random_init: false
nms: {max_waypoints: 5}
