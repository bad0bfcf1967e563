"""WZ's waypoint evaluation (wz0919/waypoint-predictor eval.py + utils.py + gen_training_data),
rule by rule, and the corrected default protocol, on the samples a C++ test writes.

  python3 wz_eval_reference.py IN.json OUT.json

IN:  {"samples": [{"logits": [1440], "target": [1440], "obstacle": [1440], "occupancy": [1440],
                   "source": [x, y, z], "yaw": h, "neighbours": [[x, y, z], ...]}, ...]}
OUT: {"cwp_compat": [per-sample metrics], "default": [...]}, each with candidates, open,
     open_occ, wayscore, delta, has_distances, chamfer, hausdorff, pred_distance.
Written from docs/reference.md sections 1, 3 and 6, independently of the C++ code.
"""
import json
import math
import sys

import numpy as np

ROWS, COLS, K, ROW_WIN, COL_WIN = 120, 12, 5, 5, 7


def softmax(logits):
    x = np.asarray(logits, dtype=np.float64)
    e = np.exp(x - x.max())
    return (e / e.sum()).reshape(ROWS, COLS)


def nms_wz(prob):
    # utils.nms on current torch: one padding row on each side (wrapped), the picked row is
    # ix / 12 in true division, the column distance wraps one-sidedly, padding rows are cut.
    p = np.concatenate([prob[-1:], prob, prob[:1]], 0)
    supp, out = p.copy(), np.zeros_like(p)
    for _ in range(K):
        ix = int(np.argmax(supp))
        out.flat[ix] = p.flat[ix]
        y, x = ix / COLS, ix % COLS
        for rr in range(p.shape[0]):
            for cc in range(COLS):
                if min(abs(cc - x), abs(cc - x + COLS)) <= COL_WIN and abs(rr - y) <= ROW_WIN:
                    supp[rr, cc] = 0
    return out[1:-1]


def nms_default(prob):
    # Corrected: integer row, circular rows, no column wrap, stop when all is suppressed.
    supp, out = prob.copy(), np.zeros_like(prob)
    for _ in range(K):
        ix = int(np.argmax(supp))
        if supp.flat[ix] <= 0:
            break
        r, c = ix // COLS, ix % COLS
        out[r, c] = prob[r, c]
        for rr in range(ROWS):
            dr = abs(rr - r)
            if min(dr, ROWS - dr) > ROW_WIN:
                continue
            supp[rr, max(0, c - COL_WIN):min(COLS, c + COL_WIN + 1)] = 0
    return out


def candidates(nms):
    # eval.py: per angle row with a kept cell, the argmax distance column.
    return [(r, int(np.argmax(nms[r]))) for r in range(ROWS) if nms[r].max() > 0]


def forward(yaw):  # habitat: yaw 0 faces -Z; (x, z)
    return np.array([-math.sin(yaw), -math.cos(yaw)])


def candidate_xz(source, yaw, row, col, mirrored):
    bearing = math.radians(3.0 * row)  # clockwise from forward
    if mirrored:  # WZ rebuilds predictions with +sin where its ground truth has -sin
        bearing = -bearing
    return np.array([source[0], source[2]]) + (col + 1) * 0.25 * forward(yaw - bearing)


def row_and_distance(source, yaw, n):
    rel = np.array([n[0] - source[0], n[2] - source[2]])
    dist = math.hypot(rel[0], rel[1])
    world_yaw = math.atan2(-rel[0], -rel[1])
    bearing = (yaw - world_yaw) % (2 * math.pi)
    return int(math.floor(math.degrees(bearing) / 3.0 + 0.5)) % ROWS, dist


def wz_ground_truth(source, yaw, neighbours):
    # gen_training_data: per row keep the farther neighbour; the ground-truth list is appended
    # after the order-dependent `continue`, and out-of-range distances (index -2) go through too.
    kept = [-1.0] * ROWS
    out = []
    for n in neighbours:
        row, dist = row_and_distance(source, yaw, n)
        if dist < kept[row]:
            continue
        kept[row] = dist
        out.append(n)
    return out


def sample_metrics(s, compat):
    prob = softmax(s["logits"])
    nms = nms_wz(prob) if compat else nms_default(prob)
    target = np.asarray(s["target"], dtype=np.float64).reshape(ROWS, COLS)
    obstacle = np.asarray(s["obstacle"]).reshape(ROWS, COLS)
    occupancy = np.asarray(s["occupancy"]).reshape(ROWS, COLS)
    cand = candidates(nms)
    gt = wz_ground_truth(s["source"], s["yaw"], s["neighbours"]) if compat else s["neighbours"]
    m = {"candidates": len(cand), "open": sum(int(obstacle[r, c] == 0) for r, c in cand),
         "open_occ": sum(int(occupancy[r, c] == 1) for r, c in cand), "wayscore": 0.0,
         "delta": float(len(cand) - len(gt)), "has_distances": False, "chamfer": 0.0,
         "hausdorff": 0.0, "pred_distance": 0.0}
    if cand:
        if compat:  # eval.py: the target under every kept cell / the candidate rows
            m["wayscore"] = float(target[nms > 0].sum()) / len(cand)
        else:  # corrected: the mean target at the candidates
            m["wayscore"] = float(sum(target[r, c] for r, c in cand)) / len(cand)
    if cand and gt:
        pred = np.array([candidate_xz(s["source"], s["yaw"], r, c, compat) for r, c in cand])
        g = np.array([[n[0], n[2]] for n in gt])
        d = np.linalg.norm(pred[:, None, :] - g[None, :, :], axis=2)
        pred_to_gt, gt_to_pred = d.min(1), d.min(0)
        m.update(has_distances=True, chamfer=0.5 * (pred_to_gt.mean() + gt_to_pred.mean()),
                 hausdorff=max(pred_to_gt.max(), gt_to_pred.max()), pred_distance=gt_to_pred.mean())
    return m


def main():
    samples = json.load(open(sys.argv[1]))["samples"]
    out = {name: [sample_metrics(s, compat) for s in samples]
           for name, compat in (("cwp_compat", True), ("default", False))}
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
