# Smoke config for eval_vln: the oracle navigator on the navigation graph's candidates, two workers.
# Run: build/bin/gen_episodes --config configs/smoke/gen_episodes.yaml --out runs/smoke_episodes
# Run: build/bin/eval_vln --config configs/smoke/eval_vln.yaml --out runs/smoke_vln
threads: 2
workers: 2
episodes:
  file: runs/smoke_episodes/val_unseen.json.gz
  gt_file: runs/smoke_episodes/val_unseen_gt.json.gz
  scenes_dir: runs/smoke_episodes/scenes
vln: {protocol: opennav, candidates: graph, max_navigator_steps: 10}
navigator: {type: oracle}
