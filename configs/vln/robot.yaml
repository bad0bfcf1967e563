# SmartWay's real-world protocol (paper Sec. V-D, Table IV) in simulation: the TurtleBot 4 /
# OAK-D Pro camera at 0.70 m and `vln.protocol: robot` (nav/runner.h: SmartWay-Code's loop, as
# the robot runs it: STOP needed and from the third decision, 20 env steps, NE / OSR at the
# move ends; the paper's 2.0 m real-world radius; 25 instructions as the paper's). Episodes
# that cross several rooms:
#   gen_episodes --config configs/vln/gen_episodes.yaml --min-rooms-crossed 2 --set houses.count=4 \
#       --set episodes.episodes_per_scene=7 --out data/episodes_robot
# The predictor: the robot-matched one (configs/waypoint/turtlebot.yaml). A habitat-camera
# checkpoint also runs here, its views resized by its model.input_adapter (logged, and recorded
# under camera_rig in metrics.json).
include: opennav.yaml
camera: {include: ../camera/turtlebot4_oakd_pro.yaml}
checkpoint: runs/demo/train_turtlebot/checkpoints/best.pt
episodes:
  file: data/episodes_robot/val_unseen.json.gz
  gt_file: data/episodes_robot/val_unseen_gt.json.gz
  scenes_dir: data/episodes_robot/scenes
  limit: 25
vln: {protocol: robot, max_navigator_steps: 20, success_radius: 2.0}
