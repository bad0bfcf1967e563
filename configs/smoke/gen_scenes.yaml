# Smoke config for gen_scenes: small houses, few pieces of furniture.
threads: 1
house:
  min_rooms: 3
  max_rooms: 3
  furniture_max: 3
