"""Reference CWP heatmaps with scipy, for tests/data/targets_test.cpp.

Reads JSON {"cases": [{"source": [x,y,z], "yaw": h, "neighbours": [[x,y,z],...]}], "compat": bool}
from argv[1] and writes {"heatmaps": [[1440 floats], ...]} to argv[2]. Written from the
definition in docs/reference.md section 3 (and WZ's gaussian_filter call), independently of the C++.
"""
import json
import math
import sys

import numpy as np
from scipy.ndimage import gaussian_filter

ROWS, COLS = 120, 12


def heatmap(source, yaw, neighbours, compat):
    target = np.zeros((ROWS, COLS))
    best = [-1.0] * ROWS
    for n in neighbours:
        dx, dz = n[0] - source[0], n[2] - source[2]
        dist = math.hypot(dx, dz)
        world_yaw = math.atan2(-dx, -dz)           # habitat: yaw 0 faces -Z
        bearing = (yaw - world_yaw) % (2 * math.pi)  # clockwise from forward
        row = int(math.floor(math.degrees(bearing) / 3.0 + 0.5)) % ROWS
        col = int(dist // 0.25) - 1
        if not (0 <= col < COLS) or dist >= 3.25:
            if not compat:
                continue
            col = -2                                 # WZ's index bug
        if dist < best[row]:
            continue
        best[row] = dist
        if not compat:
            target[row, :] = 0
        target[row, col] = 1
    if target.max() == 0:
        return np.zeros(ROWS * COLS)
    padded = np.concatenate((np.zeros((ROWS, 10)), target, np.zeros((ROWS, 10))), axis=1)
    blurred = gaussian_filter(padded, sigma=(1, 2), mode="wrap")[:, 10:10 + COLS]
    return (10 * blurred / blurred.max()).ravel()


def main():
    spec = json.load(open(sys.argv[1]))
    out = [heatmap(c["source"], c["yaw"], c["neighbours"], spec["compat"]).tolist() for c in spec["cases"]]
    json.dump({"heatmaps": out}, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
