"""The two implementations of the `fastdtw` package (slaypni/fastdtw 0.3.x), transcribed for tests:
fastdtw_py follows fastdtw/fastdtw.py (the pure-Python fallback), fastdtw_cy follows
fastdtw/_fastdtw.pyx (the extension `pip install` compiles). Both take float64 points and the
Euclidean distance VLN-CE's NDTW passes (np.linalg.norm(a - b, ord=2)), radius 1 by default, and
return (distance, warping path).

    python3 fastdtw_reference.py IN.json OUT.json
IN: [{"a": [[x,y,z]...], "b": [[x,y,z]...]}, ...]  OUT: [{"py": [d, path], "cy": [d, path]}, ...]
"""
import json
import sys

import numpy as np

INF = float("inf")


def _dist(a, b):
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b), ord=2))


def _halve(x):
    return [(np.asarray(x[i]) + np.asarray(x[i + 1])) / 2 for i in range(0, len(x) - len(x) % 2, 2)]


# ---- fastdtw.py ----
def _py_dtw(x, y, window):
    cells = window if window is not None else [(i, j) for i in range(len(x)) for j in range(len(y))]
    table = {(0, 0): (0.0, 0, 0)}
    for i, j in ((i + 1, j + 1) for i, j in cells):
        d = _dist(x[i - 1], y[j - 1])
        # min() keeps the first of equal keys: up, then left, then diagonal.
        table[i, j] = min((table.get((i - 1, j), (INF,))[0] + d, i - 1, j),
                          (table.get((i, j - 1), (INF,))[0] + d, i, j - 1),
                          (table.get((i - 1, j - 1), (INF,))[0] + d, i - 1, j - 1), key=lambda a: a[0])
    path, i, j = [], len(x), len(y)
    while not (i == j == 0):
        path.append((i - 1, j - 1))
        i, j = table[i, j][1], table[i, j][2]
    path.reverse()
    return table[len(x), len(y)][0], path


def _py_expand(path, len_x, len_y, radius):
    widened = set(path)
    for i, j in path:
        for a in range(-radius, radius + 1):
            for b in range(-radius, radius + 1):
                widened.add((i + a, j + b))
    fine = set()
    for i, j in widened:
        for a, b in ((2 * i, 2 * j), (2 * i, 2 * j + 1), (2 * i + 1, 2 * j), (2 * i + 1, 2 * j + 1)):
            fine.add((a, b))
    window, start_j = [], 0
    for i in range(len_x):
        new_start = None
        for j in range(start_j, len_y):
            if (i, j) in fine:
                window.append((i, j))
                if new_start is None:
                    new_start = j
            elif new_start is not None:
                break
        start_j = new_start
    return window


def fastdtw_py(x, y, radius=1):
    if len(x) < radius + 2 or len(y) < radius + 2:
        return _py_dtw(x, y, None)
    _, path = fastdtw_py(_halve(x), _halve(y), radius)
    return _py_dtw(x, y, _py_expand(path, len(x), len(y), radius))


# ---- _fastdtw.pyx ----
# A window is a list of (x, y, left, up, corner): the cost slots of the neighbours, slot 0 the
# origin, slot k + 1 window cell k, -1 none.
def _cy_dtw(x, y, window):
    cost = [(0.0, -1)] + [(INF, -1)] * len(window)
    value = lambda slot: cost[slot][0] if slot != -1 else INF
    for k, (xi, yi, left, up, corner) in enumerate(window):
        dt = _dist(x[xi], y[yi])
        d_left, d_up, d_corner = value(left), value(up), value(corner)
        if d_up < d_left and d_up < d_corner:
            cost[k + 1] = (d_up + dt, up)
        elif d_left < d_corner:
            cost[k + 1] = (d_left + dt, left)
        else:
            cost[k + 1] = (d_corner + dt, corner)
    path, slot = [], len(window)
    while slot != 0:
        path.append((window[slot - 1][0], window[slot - 1][1]))
        slot = cost[slot][1]
    path.reverse()
    return cost[-1][0], path


def _cy_full(len_x, len_y):
    window, idx = [], 0
    for xi in range(len_x):
        for yi in range(len_y):
            if xi == yi == 0:
                window.append((0, 0, -1, -1, 0))
            else:
                left = -1 if (yi == 0 and xi > 0) else idx
                up = -1 if (xi == 0 and yi > 0) else idx - len_y + 1
                corner = -1 if (left == -1 or up == -1) else up - 1
                if left == 0:
                    left = -1
                window.append((xi, yi, left, up, corner))
            idx += 1
    return window


def _cy_expand(path, len_x, len_y, radius):
    max_x, max_y = path[-1]
    low1, high1 = [0] * (max_x + 1), [0] * (max_x + 1)
    prev_y, cur_x = 0, -1
    for xi, yi in path:
        if xi != cur_x:
            cur_x = xi
            low1[xi] = yi
            if cur_x > 0:
                high1[xi - 1] = prev_y
        prev_y = yi
    high1[max_x] = prev_y
    n2 = max_x + radius + 1
    low2, high2 = [0] * n2, [0] * n2
    for xi in range(max_x + 1):
        low2[xi] = max(0, low1[max(0, xi - radius)] - radius)
        high2[xi] = min(max_y + radius, high1[min(max_x, xi + radius)] + radius)
    for xi in range(max_x + 1, n2):
        low2[xi], high2[xi] = low2[xi - 1], high2[xi - 1]
    n3 = min(len_x, 2 * n2)
    low3, high3 = [0] * n3, [0] * n3
    for xi in range(n2):
        for row in (2 * xi, 2 * xi + 1):
            if row < len_x:
                low3[row], high3[row] = 2 * low2[xi], min(len_y - 1, 2 * high2[xi] + 1)
    window, idx = [], 0
    for xi in range(n3):
        for yi in range(low3[xi], high3[xi] + 1):
            if xi == 0 and yi == 0:
                window.append((0, 0, -1, -1, 0))
                idx += 1
                continue
            left = -1 if yi == low3[xi] else idx
            if xi == 0 or yi > high3[xi - 1]:
                up = -1
            else:
                up = idx - (min(len_y - 1, high3[xi - 1]) - low3[xi] + 1) + 1
                if up == 0:
                    up = -1
            if xi == 0 or yi < low3[xi - 1] + 1 or yi > high3[xi - 1]:
                corner = -1
            else:
                corner = up - 1
            window.append((xi, yi, left, up, corner))
            idx += 1
    return window


def fastdtw_cy(x, y, radius=1):
    x, y = [np.asarray(p, dtype=np.float64) for p in x], [np.asarray(p, dtype=np.float64) for p in y]
    if len(x) < radius + 2 or len(y) < radius + 2:
        return _cy_dtw(x, y, _cy_full(len(x), len(y)))
    _, path = fastdtw_cy(_halve(x), _halve(y), radius)
    return _cy_dtw(x, y, _cy_expand(path, len(x), len(y), radius))


def main():
    pairs = json.load(open(sys.argv[1]))
    out = [{"py": list(fastdtw_py(p["a"], p["b"])), "cy": list(fastdtw_cy(p["a"], p["b"]))} for p in pairs]
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
