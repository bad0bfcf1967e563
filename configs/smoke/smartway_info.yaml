# Smoke config for smartway_info: the TurtleBot rig, so includes and overrides are exercised.
# Run: build/bin/smartway_info --config configs/smoke/smartway_info.yaml --out runs/smoke_info
threads: 1
camera:
  include: ../camera/turtlebot4_oakd_pro.yaml
