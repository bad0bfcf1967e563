# The SmartWay row trained with the head in bf16 (CPU autocast over fp32 master weights), for the
# ablation table's "does bf16 training change the metrics" row. Validation, eval_waypoint and the
# export run the head the same way (model::Precision).
include: smartway.yaml
model:
  precision: {head: bf16}
