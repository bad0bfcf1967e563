"""VLN-CE episode metrics (docs/reference.md section 7) in numpy with exact DTW, on the inputs a C++
test writes. python3 vln_metrics_reference.py IN.json OUT.json

IN:  {"episodes": [{"path": [[x,y,z]...], "distance_to_goal": [...], "reference": [[x,y,z]...],
                    "start_distance": d0, "success_radius": r, "stop_called": bool,
                    "forward_steps": n, "collided_steps": k, "move_ends": [k...]}, ...],
     "rules": {"success_needs_stop", "inclusive", "endpoints_only", "dtw_drop_repeats"}}
OUT: [{"tl", "ne", "oracle_success", "success", "spl", "ndtw", "ndtw_fastdtw", "ndtw_fastdtw_py",
       "sdtw", "collision_rate"}, ...]
The fastdtw columns use fastdtw_reference.py, transcriptions of the package's two implementations
(radius 1); the package itself is not installable here (not in Debian).
"""
import json
import sys

import numpy as np

from fastdtw_reference import fastdtw_cy, fastdtw_py


def dtw(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    cost = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    table = np.full((len(a) + 1, len(b) + 1), np.inf)
    table[0, 0] = 0.0
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            table[i, j] = cost[i - 1, j - 1] + min(table[i - 1, j], table[i, j - 1], table[i - 1, j - 1])
    return table[len(a), len(b)]


def metrics(e, rules):
    path = np.asarray(e["path"], dtype=np.float64)
    tl = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0
    d = e["distance_to_goal"]
    ne, radius = d[-1], e["success_radius"]
    inside = (lambda x: x <= radius) if rules["inclusive"] else (lambda x: x < radius)
    measured = [d[0]] + [d[k] for k in e["move_ends"]] if rules["endpoints_only"] else d
    success = inside(ne) and (e["stop_called"] or not rules["success_needs_stop"])
    d0 = e["start_distance"]
    spl = d0 / max(d0, tl) if success else 0.0
    walked = list(path)
    if rules["dtw_drop_repeats"]:  # VLN-CE's NDTW measure skips a position equal to the last
        walked = [p for k, p in enumerate(path) if k == 0 or list(p) != list(path[k - 1])]
    ndtw_of = lambda dist: float(np.exp(-dist / (len(e["reference"]) * 3.0)))
    ndtw = ndtw_of(dtw(walked, e["reference"]))
    return {"tl": tl, "ne": ne, "oracle_success": any(inside(x) for x in measured), "success": bool(success),
            "spl": spl, "ndtw": ndtw, "ndtw_fastdtw": ndtw_of(fastdtw_cy(walked, e["reference"])[0]),
            "ndtw_fastdtw_py": ndtw_of(fastdtw_py(walked, e["reference"])[0]), "sdtw": ndtw if success else 0.0,
            "collision_rate": e["collided_steps"] / e["forward_steps"] if e["forward_steps"] else 0.0}


def main():
    data = json.load(open(sys.argv[1]))
    json.dump([metrics(e, data["rules"]) for e in data["episodes"]], open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
