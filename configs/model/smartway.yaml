# SmartWay enhanced waypoint predictor: DINOv2 ViT-S/14 (4 registers) + DD-PPO depth,
# masked cross-attention fusion.
rgb_encoder: dinov2_vits14_reg
fusion: cross_attention
weights:
  rgb: checkpoints/dinov2_vits14_reg.pt
  depth: checkpoints/ddppo_gibson_2plus.pt
  predictor: checkpoints/smartway_predictor.pt   # its 12 unused keys are accepted by name
random_init: false
precision: fp32          # bf16: encoders in bfloat16 (see README for speed and deviation)
predictor_bf16: false
nms: {max_waypoints: 5}
