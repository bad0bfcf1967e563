# SmartWay's Table I conditions on R2R-CE: the 100 Open-Nav episodes on MP3D meshes (paths in
# r2r_ce_mp3d.yaml: get the episodes from YanyuanQiao/Open-Nav, the meshes from MP3D), GPT-4o,
# RAM++ tags through a TorchScript export (scripts/export_ram.py; README "Object tags"),
# the SmartWay predictor (hf_dinov2 input, upstream NMS), and the smartway protocol and style (README "Protocols").
include: r2r_ce_mp3d.yaml
checkpoint: runs/smartway/checkpoints/best.pt   # a train_waypoint checkpoint of configs/model/smartway.yaml
vln: {protocol: smartway, candidates: predicted, max_navigator_steps: 20}
navigator:
  type: mllm
  style: smartway
  prompts: configs/prompts/smartway
  backtrack: last
  tagger: {type: torchscript, model: checkpoints/ram_plus.pt, labels: checkpoints/ram_plus_tags.txt,
           thresholds: checkpoints/ram_plus_thresholds.txt, delete: checkpoints/ram_plus_delete.txt,
           order: label_list, max_tags: 0, input_px: 384}
llm:
  include: ../llm/openai.yaml
  jpeg_quality: 75
