# Smoke config for gen_episodes: two small houses, a few short episodes (run by eval_vln.yaml's chain).
threads: 1
house: {min_rooms: 4, max_rooms: 4, furniture_max: 4}
graph: {spacing_m: 1.5, max_viewpoints: 40}
houses: {count: 2, seed: 700}
episodes: {episodes_per_scene: 3, min_edges: 2, max_edges: 7, min_length_m: 3.0, max_length_m: 20.0}
