# A rig-robust waypoint predictor: the demo's recipe trained on the TurtleBot 4 / OAK-D Pro renders
# and the habitat-camera renders of the same 16 houses together (train.extra_train_data), so one
# checkpoint serves both cameras; validation and best.pt on the robot's val_seen. The checkpoint
# records both rigs, so neither counts as a rig change (model::adaptRig).
#   train_waypoint --config configs/waypoint/turtlebot_mixed.yaml --out runs/demo/train_mixed
include: turtlebot.yaml
train:
  extra_train_data: [runs/demo/waypoints/train.h5]
  epochs: 12            # twice the samples per epoch: about the same 800 steps as turtlebot.yaml
