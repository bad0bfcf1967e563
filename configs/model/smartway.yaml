# SmartWay enhanced waypoint predictor: DINOv2 ViT-S/14 (4 registers) + DD-PPO depth,
# masked cross-attention fusion.
rgb_encoder: dinov2_vits14_reg
fusion: cross_attention
rgb_preprocess: hf_dinov2   # SmartWay-Code feeds DINOv2 through HF's dinov2-small processor (256 bicubic, crop 224)
weights:
  rgb: checkpoints/dinov2_vits14_reg.pt
  depth: checkpoints/ddppo_gibson_2plus.pt
  predictor: checkpoints/smartway_predictor.pt   # its 12 unused keys are accepted by name
random_init: false
precision: {rgb: auto, depth: auto, head: auto}   # auto: bf16 encoders where the CPU has native bf16 (README "Precision")
nms: {max_waypoints: 5, cwp_compat: true}   # upstream's NMS (utils.py), as the released predictor was used
