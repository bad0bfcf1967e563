"""VLN-CE episode metrics (reference.md section 7) in numpy with exact DTW, on the inputs a C++
test writes. python3 vln_metrics_reference.py IN.json OUT.json

IN:  {"episodes": [{"path": [[x,y,z]...], "distance_to_goal": [...], "reference": [[x,y,z]...],
                    "start_distance": d0, "success_radius": r, "stop_called": bool,
                    "forward_steps": n, "collided_steps": k}, ...], "rule": "stop_inside"|"final_inside"}
OUT: [{"tl", "ne", "oracle_success", "success", "spl", "ndtw", "ndtw_fast", "sdtw", "collision_rate"}, ...]
ndtw_fast uses a transcription of the fastdtw package's algorithm (radius 1), which VLN-CE calls;
the package itself is not installable here (not in Debian), so identity with it is not checked.
"""
import json
import sys

import numpy as np


def dtw(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    cost = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    table = np.full((len(a) + 1, len(b) + 1), np.inf)
    table[0, 0] = 0.0
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            table[i, j] = cost[i - 1, j - 1] + min(table[i - 1, j], table[i, j - 1], table[i - 1, j - 1])
    return table[len(a), len(b)]


def _dtw_window(x, y, window):
    # fastdtw's __dtw: cells outside the window are infinite; ties go up, left, then diagonal.
    inf = float("inf")
    cost = {(0, 0): (0.0, 0, 0)}
    cells = window if window is not None else [(i, j) for i in range(len(x)) for j in range(len(y))]
    for i, j in ((i + 1, j + 1) for i, j in cells):
        d = float(np.linalg.norm(np.asarray(x[i - 1]) - np.asarray(y[j - 1])))
        cost[i, j] = min((cost.get((i - 1, j), (inf,))[0] + d, i - 1, j),
                         (cost.get((i, j - 1), (inf,))[0] + d, i, j - 1),
                         (cost.get((i - 1, j - 1), (inf,))[0] + d, i - 1, j - 1), key=lambda a: a[0])
    path, i, j = [], len(x), len(y)
    while not (i == j == 0):
        path.append((i - 1, j - 1))
        i, j = cost[i, j][1], cost[i, j][2]
    path.reverse()
    return cost[len(x), len(y)][0], path


def _expand_window(path, len_x, len_y, radius):
    widened = set(path)
    for i, j in path:
        for a in range(-radius, radius + 1):
            for b in range(-radius, radius + 1):
                widened.add((i + a, j + b))
    fine = set()
    for i, j in widened:
        for a, b in ((i * 2, j * 2), (i * 2, j * 2 + 1), (i * 2 + 1, j * 2), (i * 2 + 1, j * 2 + 1)):
            fine.add((a, b))
    window, start_j = [], 0
    for i in range(len_x):
        new_start_j = None
        for j in range(start_j, len_y):
            if (i, j) in fine:
                window.append((i, j))
                if new_start_j is None:
                    new_start_j = j
            elif new_start_j is not None:
                break
        start_j = new_start_j
    return window


def fastdtw(x, y, radius=1):
    """The fastdtw package's algorithm (Salvador & Chan), transcribed: halve, recurse, widen."""
    if len(x) < radius + 2 or len(y) < radius + 2:
        return _dtw_window(x, y, None)
    half = lambda p: [(np.asarray(p[i]) + np.asarray(p[i + 1])) / 2 for i in range(0, len(p) - len(p) % 2, 2)]
    _, path = fastdtw(half(x), half(y), radius)
    return _dtw_window(x, y, _expand_window(path, len(x), len(y), radius))


def metrics(e, rule):
    path = np.asarray(e["path"], dtype=np.float64)
    tl = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0
    d = e["distance_to_goal"]
    ne, radius = d[-1], e["success_radius"]
    success = (e["stop_called"] and ne < radius) if rule == "stop_inside" else ne <= radius
    d0 = e["start_distance"]
    spl = d0 / max(d0, tl) if success else 0.0
    ndtw = float(np.exp(-dtw(path, e["reference"]) / (len(e["reference"]) * 3.0)))
    ndtw_fast = float(np.exp(-fastdtw(list(path), e["reference"])[0] / (len(e["reference"]) * 3.0)))
    return {"tl": tl, "ne": ne, "oracle_success": any(x < radius for x in d), "success": bool(success),
            "spl": spl, "ndtw": ndtw, "ndtw_fast": ndtw_fast, "sdtw": ndtw if success else 0.0,
            "collision_rate": e["collided_steps"] / e["forward_steps"] if e["forward_steps"] else 0.0}


def main():
    data = json.load(open(sys.argv[1]))
    json.dump([metrics(e, data["rule"]) for e in data["episodes"]], open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
