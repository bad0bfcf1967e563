# The VLN-CE protocol: success needs STOP and NE < 3 m, at most 500 low-level actions (15 deg turns,
# 0.25 m steps). Same episodes and predictor as configs/vln/opennav.yaml.
include: opennav.yaml
vln: {protocol: vlnce, max_actions: 500}
