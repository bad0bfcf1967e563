# SmartWay's real-world protocol in simulation (Table IV): the TurtleBot 4 / OAK-D Pro camera at
# 0.70 m, success within 2.0 m, instructions that cross several rooms:
#   gen_episodes --config configs/vln/gen_episodes.yaml --min-rooms-crossed 2 --set houses.count=4 \
#       --set episodes.episodes_per_scene=7 --out data/episodes_robot     (then --limit 25 here)
# A predictor trained on the habitat camera is evaluated across rigs (images resized for its encoders).
include: opennav.yaml
camera: {include: ../camera/turtlebot4_oakd_pro.yaml}
eval: {allow_rig_change: true}
episodes:
  file: data/episodes_robot/val_unseen.json.gz
  gt_file: data/episodes_robot/val_unseen_gt.json.gz
  scenes_dir: data/episodes_robot/scenes
  limit: 25
vln: {protocol: robot, success_radius: 2.0}
