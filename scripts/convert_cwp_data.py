#!/usr/bin/env python3
"""Convert the CWP waypoint data released by WZ (wz0919/waypoint-predictor) into the
SmartWay C++ HDF5 schema (README, "Waypoint data schema"), so the MP3D data a user already
has trains here.

Input (WZ's gen_training_data output):
  --json   {scan: {node: {target [120][12], obstacle [120][12], weight, source_pos [x, z],
                          target_pos [[x, z], ...]}}}
  --images a folder of <scan>_<node>_mp3d_imgs.pkl pickles, each {'rgb': uint8 [12,224,224,3],
           'depth': float16 [12,256,256,1] normalised to [0, 1] of 10 m}
Output: one HDF5 file (written to a temporary name, then renamed).

Conventions: WZ's panorama view 0 faces +Z and its rows count clockwise from there, which is
the habitat yaw pi, so every sample gets yaw = pi. WZ keeps only x and z: y is stored as 0.
The occupancy mask (not in WZ's data) is computed from the depth views as SmartWay defines it.
Run with Debian's python3 (python3-numpy, python3-h5py):
  /usr/bin/python3 scripts/convert_cwp_data.py --json train.json --images imgs/ --out train.h5
"""
import argparse
import json
import math
import os
import pickle
import sys

import numpy as np

try:
    import h5py
except ImportError:  # pragma: no cover
    sys.exit("convert_cwp_data: needs h5py (apt-get install python3-h5py; use /usr/bin/python3)")

ROWS, COLS, VIEWS = 120, 12, 12
SCHEMA_VERSION = 1
RIG = {"name": "r2r_habitat", "num_views": 12, "camera_height_m": 1.25,
       "rgb": {"width": 224, "height": 224, "hfov_deg": 90.0},
       "depth": {"width": 256, "height": 256, "hfov_deg": 90.0, "min_depth_m": 0.0,
                 "max_depth_m": 10.0, "normalize": True}}


class BadInput(Exception):
    pass


def occupancy_mask(depth_views, rig, min_h=0.1, max_h=1.5, views=(0, 3, 6, 9)):
    """M[row][j] = 1 if 0.25 (j+1) <= D[row]; D = nearest obstacle point per row (docs/reference.md 4)."""
    d = rig["depth"]
    h, w = d["height"], d["width"]
    f = w / (2 * math.tan(math.radians(d["hfov_deg"]) / 2))
    u = (np.arange(w) + 0.5 - w / 2) / f
    v = -(np.arange(h) + 0.5 - h / 2) / f
    nearest = np.full(ROWS, d["max_depth_m"], dtype=np.float64)
    for k in views:
        z = depth_views[k].astype(np.float64)
        if d["normalize"]:
            z = d["min_depth_m"] + z * (d["max_depth_m"] - d["min_depth_m"])
        x = u[None, :] * z
        height = rig["camera_height_m"] + v[:, None] * z
        ok = (z > 0) & (z < d["max_depth_m"] - 1e-4) & (height >= min_h) & (height <= max_h)
        bearing = math.radians(k * 360.0 / rig["num_views"]) + np.arctan2(x, z)
        rows = np.floor(np.degrees(bearing) / 3.0 + 0.5).astype(np.int64) % ROWS
        dist = np.hypot(x, z)
        np.minimum.at(nearest, rows[ok], dist[ok])
    cols = 0.25 * (np.arange(COLS) + 1)
    return (cols[None, :] <= nearest[:, None]).astype(np.uint8)


def load_nodes(json_path, image_dir):
    with open(json_path) as f:
        data = json.load(f)
    if not isinstance(data, dict):
        raise BadInput(f"{json_path}: top level must map scan ids to nodes")
    for scan, nodes in data.items():
        if not isinstance(nodes, dict):
            raise BadInput(f"{json_path}: scan {scan!r} must map node ids to records")
        for node, rec in nodes.items():
            for key in ("target", "obstacle", "source_pos", "target_pos"):
                if key not in rec:
                    raise BadInput(f"{json_path}: {scan}/{node} has no {key!r}")
            pkl = os.path.join(image_dir, f"{scan}_{node}_mp3d_imgs.pkl")
            if not os.path.exists(pkl):
                raise BadInput(f"missing image pickle {pkl}")
            yield scan, node, rec, pkl


def convert(json_path, image_dir, out_path):
    nodes = list(load_nodes(json_path, image_dir))
    n = len(nodes)
    tmp = os.path.join(os.path.dirname(os.path.abspath(out_path)), "." + os.path.basename(out_path) + ".partial")
    neighbour_total = sum(len(rec["target_pos"]) for _, _, rec, _ in nodes)
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["schema"] = "smartway.waypoints"
            f.attrs["schema_version"] = np.int32(SCHEMA_VERSION)
            f.attrs["camera_rig"] = json.dumps(RIG)
            f.attrs["targets"] = json.dumps({"source": "wz0919/waypoint-predictor", "cwp_compat": True})
            c = dict(compression="gzip", compression_opts=4, shuffle=True)
            rgb = f.create_dataset("rgb", (n, VIEWS, 224, 224, 3), "u1", chunks=(1, VIEWS, 224, 224, 3), **c)
            depth = f.create_dataset("depth", (n, VIEWS, 256, 256), "f2", chunks=(1, VIEWS, 256, 256), **c)
            target = f.create_dataset("target", (n, ROWS, COLS), "f4", **c)
            obstacle = f.create_dataset("obstacle", (n, ROWS, COLS), "u1", **c)
            occupancy = f.create_dataset("occupancy", (n, ROWS, COLS), "u1", **c)
            position = f.create_dataset("position", (n, 3), "f4")
            f.create_dataset("yaw", data=np.full(n, math.pi, "f4"))
            scene_id = f.create_dataset("scene_id", (n,), "S64")
            viewpoint_id = f.create_dataset("viewpoint_id", (n,), "S64")
            offsets = np.zeros(n + 1, "i8")
            neighbours = np.zeros((neighbour_total, 3), "f4")
            at = 0
            for i, (scan, node, rec, pkl) in enumerate(nodes):
                with open(pkl, "rb") as p:
                    imgs = pickle.load(p)
                r, d = np.asarray(imgs["rgb"]), np.asarray(imgs["depth"])
                if r.shape != (VIEWS, 224, 224, 3) or d.shape[:3] != (VIEWS, 256, 256):
                    raise BadInput(f"{pkl}: rgb {r.shape} / depth {d.shape}, expected (12,224,224,3) / (12,256,256,1)")
                t, o = np.asarray(rec["target"], "f4"), np.asarray(rec["obstacle"], "u1")
                if t.shape != (ROWS, COLS) or o.shape != (ROWS, COLS):
                    raise BadInput(f"{scan}/{node}: target/obstacle must be 120 x 12")
                depth_views = d.reshape(VIEWS, 256, 256)
                rgb[i], depth[i], target[i], obstacle[i] = r, depth_views, t, o
                occupancy[i] = occupancy_mask(depth_views, RIG)
                sx, sz = rec["source_pos"]
                position[i] = (sx, 0.0, sz)
                scene_id[i], viewpoint_id[i] = scan.encode(), node.encode()
                for tx, tz in rec["target_pos"]:
                    neighbours[at] = (tx, 0.0, tz)
                    at += 1
                offsets[i + 1] = at
            f.create_dataset("neighbour_positions", data=neighbours, maxshape=(None, 3), chunks=(1024, 3))
            f.create_dataset("neighbour_offsets", data=offsets)
        os.replace(tmp, out_path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", required=True, help="WZ target JSON")
    ap.add_argument("--images", required=True, help="folder of <scan>_<node>_mp3d_imgs.pkl")
    ap.add_argument("--out", required=True, help="output HDF5 file")
    args = ap.parse_args()
    try:
        n = convert(args.json, args.images, args.out)
    except (BadInput, OSError, ValueError, KeyError, pickle.UnpicklingError) as e:
        print(f"convert_cwp_data: {e}", file=sys.stderr)
        return 2
    print(f"convert_cwp_data: wrote {n} samples to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
