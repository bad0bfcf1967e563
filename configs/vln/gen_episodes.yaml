# R2R-like episodes in unseen procedural houses (seeds 900+, disjoint from the waypoint data's
# train houses): 3-7 graph edges, 5-20 m, goal radius 3 m.
include: ../sim/houses.yaml   # house: and navmesh: of the embedded default houses
threads: 0
graph: {spacing_m: 1.3, max_viewpoints: 200}   # as dense as the waypoint data (and MP3D)
houses: {count: 8, seed: 900}
episodes: {episodes_per_scene: 10, min_edges: 3, max_edges: 7, min_length_m: 5.0, max_length_m: 20.0}
