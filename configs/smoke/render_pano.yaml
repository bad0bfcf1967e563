# Smoke config for render_pano: tiny images.
threads: 1
camera:
  include: ../camera/r2r_habitat.yaml
  rgb: {width: 32, height: 32}
  depth: {width: 32, height: 32}
