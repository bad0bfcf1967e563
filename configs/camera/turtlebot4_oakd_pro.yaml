# TurtleBot 4 with an OAK-D Pro (SmartWay real-robot setup, reference.md section 2).
# 12 images at 30 deg steps; the camera is 0.70 m above the floor. The IMX378 RGB camera has
# HFOV 66 / VFOV 54 deg: 224 x 176 keeps that aspect with square pixels. Stereo depth has
# HFOV 80 deg; 256 x 160 keeps the 640 x 400 stereo aspect. The stereo pair (7.5 cm baseline)
# gives no usable depth nearer than about 0.2 m.
name: turtlebot4_oakd_pro
num_views: 12
camera_height_m: 0.70
rgb:
  width: 224
  height: 176
  hfov_deg: 66
depth:
  width: 256
  height: 160
  hfov_deg: 80
  min_depth_m: 0.2
  max_depth_m: 10.0
  normalize: true
