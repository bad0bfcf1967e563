"""VLN-CE episode metrics (reference.md section 7) in numpy with exact DTW, on the inputs a C++
test writes. python3 vln_metrics_reference.py IN.json OUT.json

IN:  {"episodes": [{"path": [[x,y,z]...], "distance_to_goal": [...], "reference": [[x,y,z]...],
                    "start_distance": d0, "success_radius": r, "stop_called": bool,
                    "forward_steps": n, "collided_steps": k}, ...], "rule": "stop_inside"|"final_inside"}
OUT: [{"tl", "ne", "oracle_success", "success", "spl", "ndtw", "sdtw", "collision_rate"}, ...]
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


def metrics(e, rule):
    path = np.asarray(e["path"], dtype=np.float64)
    tl = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0
    d = e["distance_to_goal"]
    ne, radius = d[-1], e["success_radius"]
    success = (e["stop_called"] and ne < radius) if rule == "stop_inside" else ne <= radius
    d0 = e["start_distance"]
    spl = d0 / max(d0, tl) if success else 0.0
    ndtw = float(np.exp(-dtw(path, e["reference"]) / (len(e["reference"]) * 3.0)))
    return {"tl": tl, "ne": ne, "oracle_success": any(x < radius for x in d), "success": bool(success),
            "spl": spl, "ndtw": ndtw, "sdtw": ndtw if success else 0.0,
            "collision_rate": e["collided_steps"] / e["forward_steps"] if e["forward_steps"] else 0.0}


def main():
    data = json.load(open(sys.argv[1]))
    json.dump([metrics(e, data["rule"]) for e in data["episodes"]], open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
