# VLN-CE R2R sensors on habitat v0.1.7 (reference.md section 2).
name: r2r_habitat
num_views: 12          # view k faces k*30 deg clockwise of forward
camera_height_m: 1.25  # metres above the agent's base
rgb:
  width: 224
  height: 224
  hfov_deg: 90
depth:
  width: 256
  height: 256
  hfov_deg: 90
  min_depth_m: 0.0
  max_depth_m: 10.0
  normalize: true      # stored depth = z / 10 in [0, 1]
