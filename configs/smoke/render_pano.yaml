# Smoke config for render_pano: tiny images. simple_room.glb is one of habitat-sim's test assets
# (facebookresearch/habitat-sim, MIT): put it under data/scenes/habitat_test_assets/.
# Run: build/bin/render_pano --config configs/smoke/render_pano.yaml --scene data/scenes/habitat_test_assets/simple_room.glb --up-axis z --position=3,0.15,3 --heading 30 --out runs/smoke_pano
threads: 1
camera:
  include: ../camera/r2r_habitat.yaml
  rgb: {width: 32, height: 32}
  depth: {width: 32, height: 32}
