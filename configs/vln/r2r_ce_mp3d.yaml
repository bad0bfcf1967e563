# R2R-CE on MP3D (the Open-Nav / SmartWay zero-shot protocol): the 100 Open-Nav episodes, MP3D
# meshes under scenes_dir as mp3d/<scan>/<scan>.glb (Z-up), the trained predictor's candidates.
threads: 0
workers: 2
episodes:
  file: ../shared/data/r2r_ce/val_unseen/OpenNav_R2R-CE_100_bertidx.json.gz
  gt_file: ../shared/data/r2r_ce/val_unseen/val_unseen_gt.json.gz
  scenes_dir: data/scene_datasets        # holds mp3d/<scan>/<scan>.glb
  up_axis: z
checkpoint: runs/smartway/checkpoints/best.pt
camera: {include: ../camera/r2r_habitat.yaml}
vln: {protocol: opennav, candidates: predicted, max_navigator_steps: 6}
navigator: {type: oracle}
