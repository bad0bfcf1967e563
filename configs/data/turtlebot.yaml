# The embedded default waypoint dataset rendered with the robot's camera: the TurtleBot 4 /
# OAK-D Pro preset (configs/camera/turtlebot4_oakd_pro.yaml: 0.70 m, RGB 224 x 176 at 66 deg,
# depth 256 x 160 at 80 deg), the same procedural houses, graphs and targets as synthetic.yaml.
# The occupancy mask takes all 12 views (80 deg views leave gaps between 0/90/180/270).
#   build_waypoint_data --config configs/data/turtlebot.yaml --out data/waypoints_turtlebot
include: synthetic.yaml
camera:
  include: ../camera/turtlebot4_oakd_pro.yaml
