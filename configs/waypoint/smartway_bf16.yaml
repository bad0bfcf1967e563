# The SmartWay row trained with the predictor in bf16 (CPU autocast, fp32 master weights), for the
# ablation table's "does bf16 training change the metrics" row. Inference runs the head in bf16.
include: smartway.yaml
model:
  predictor_bf16: true
