# Smoke config for gen_scenes: small houses, few pieces of furniture.
# Run: build/bin/gen_scenes --config configs/smoke/gen_scenes.yaml --count 2 --seed 7 --out runs/smoke_scenes
threads: 1
house:
  min_rooms: 3
  max_rooms: 3
  furniture_max: 3
