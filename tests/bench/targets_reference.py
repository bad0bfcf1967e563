"""numpy/scipy reference of the heatmap target step (WZ's gaussian_filter pipeline), timed the
way bench_data times BM_HeatmapTargets: 4 random neighbours per viewpoint.
    /usr/bin/python3 tests/bench/targets_reference.py
"""
import math
import sys
import time

import numpy as np

sys.path.insert(0, "tests/data")
from heatmap_reference import heatmap  # noqa: E402

rng = np.random.default_rng(1)
sets = [rng.uniform(-3, 3, size=(4, 3)) for _ in range(256)]
for s in sets:
    s[:, 1] = 0
n = 0
start = time.perf_counter()
while time.perf_counter() - start < 2.0:
    heatmap([0, 0, 0], 0.3, sets[n % 256].tolist(), False)
    n += 1
rate = n / (time.perf_counter() - start)
print(f"numpy/scipy heatmap targets: {rate:.0f} viewpoints/s")
