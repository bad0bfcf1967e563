# The oracle navigator on the navigation graph's candidates over episodes from
# configs/vln/gen_episodes.yaml (gen_episodes --config configs/vln/gen_episodes.yaml --out data/episodes):
# the upper bound of the loop. Predicted candidates: set vln.candidates: predicted and checkpoint.
threads: 0
workers: 2
episodes:
  file: data/episodes/val_unseen.json.gz
  gt_file: data/episodes/val_unseen_gt.json.gz
  scenes_dir: data/episodes/scenes
vln: {protocol: opennav, candidates: graph}
navigator: {type: oracle}
