# Smoke config for smartway_info: the TurtleBot rig, so includes and overrides are exercised.
threads: 1
camera:
  include: ../camera/turtlebot4_oakd_pro.yaml
