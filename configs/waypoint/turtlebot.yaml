# A robot-matched waypoint predictor: the demo's recipe (demo.yaml) trained on the TurtleBot 4 /
# OAK-D Pro renders of configs/data/turtlebot.yaml. model.input_adapter: resize (the default)
# brings the 256 x 160 depth to the DD-PPO encoder's 256 x 256 in training, evaluation, the
# export and navigate_step alike; the checkpoint records it with the training rig.
#   build_waypoint_data --config configs/data/turtlebot.yaml --out runs/demo/waypoints_turtlebot
#   train_waypoint --config configs/waypoint/turtlebot.yaml --out runs/demo/train_turtlebot
include: demo.yaml
model:
  input_adapter: resize
train:
  train_data: runs/demo/waypoints_turtlebot/train.h5
  val_data: runs/demo/waypoints_turtlebot/val_seen.h5
