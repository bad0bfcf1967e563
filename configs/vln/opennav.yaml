# The Open-Nav-family zero-shot protocol on the embedded default (README "Protocols"; SmartWay's own is
# configs/vln/smartway.yaml): final NE <= 3 m
# counts, 6 navigator steps. Episodes: gen_episodes --config configs/vln/gen_episodes.yaml --out data/episodes;
# the predictor: the demo's (scripts/demo.sh) or any train_waypoint checkpoint.
threads: 0
workers: 2
checkpoint: runs/demo/train/checkpoints/best.pt
episodes:
  file: data/episodes/val_unseen.json.gz
  gt_file: data/episodes/val_unseen_gt.json.gz
  scenes_dir: data/episodes/scenes
vln: {protocol: opennav, candidates: predicted, max_navigator_steps: 6}
navigator: {type: landmark}   # the offline default; mllm comes with the MLLM navigator
