# R2R-CE on MP3D under the Open-Nav-family protocol (opennav; SmartWay's own: smartway_r2r_ce.yaml):
# the 100 Open-Nav episodes (get them from YanyuanQiao/Open-Nav into data/r2r_ce/val_unseen/), MP3D
# meshes under scenes_dir as mp3d/<scan>/<scan>.glb (Z-up), the trained predictor's candidates.
threads: 0
workers: 2
episodes:
  file: data/r2r_ce/val_unseen/OpenNav_R2R-CE_100_bertidx.json.gz
  gt_file: data/r2r_ce/val_unseen/val_unseen_gt.json.gz
  scenes_dir: data/scene_datasets        # holds mp3d/<scan>/<scan>.glb
  up_axis: z
checkpoint: runs/smartway/checkpoints/best.pt
camera: {include: ../camera/r2r_habitat.yaml}
vln: {protocol: opennav, candidates: predicted, max_navigator_steps: 6}
navigator: {type: oracle}
