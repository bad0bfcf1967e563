#!/usr/bin/env python3
"""Turn a Python checkpoint into the plain {name: tensor} dict SmartWay C++ loads
(torch.save({k: v}) -> torch::pickle_load), keeping the original parameter names.

  /usr/bin/python3 scripts/export_weights.py IN.pth OUT.pt [--kind auto|plain|ddppo|cwp]

Recognised layouts (--kind auto picks one):
  plain   a state dict: torchvision resnet50, DINOv2 hub weights, or a SmartWay checkpoint
  ddppo   habitat DD-PPO checkpoints ({'state_dict': ..., 'config': ...}, e.g.
          gibson-2plus-resnet50.pth): keeps actor_critic.net.visual_encoder.* only
  cwp     WZ / DC waypoint checkpoints ({'predictor': {'state_dict': ...}})
A 'module.' prefix (DataParallel) is removed. Exit code 2 for an unrecognised file.
"""
import argparse
import sys

import torch

ENCODER_PREFIX = "actor_critic.net.visual_encoder."


def tensors_only(d, where):
    out = {}
    for k, v in d.items():
        if not isinstance(v, torch.Tensor):
            raise ValueError(f"{where}: entry {k!r} is a {type(v).__name__}, not a tensor")
        out[k[len("module."):] if k.startswith("module.") else k] = v.detach().cpu().contiguous()
    return out


def detect(obj):
    if isinstance(obj, dict) and "predictor" in obj and isinstance(obj["predictor"], dict) and "state_dict" in obj["predictor"]:
        return "cwp"
    if isinstance(obj, dict) and "state_dict" in obj and any(k.startswith(ENCODER_PREFIX) for k in obj["state_dict"]):
        return "ddppo"
    if isinstance(obj, dict) and obj and all(isinstance(v, torch.Tensor) for v in obj.values()):
        return "plain"
    raise ValueError("unrecognised checkpoint layout (not a state dict, a DD-PPO or a CWP checkpoint)")


def export(obj, kind):
    kind = detect(obj) if kind == "auto" else kind
    if kind == "cwp":
        return tensors_only(obj["predictor"]["state_dict"], "predictor.state_dict")
    if kind == "ddppo":
        sd = {k: v for k, v in obj["state_dict"].items() if k.startswith(ENCODER_PREFIX)}
        if not sd:
            raise ValueError("no actor_critic.net.visual_encoder.* keys")
        return tensors_only(sd, "state_dict")
    if kind == "plain":
        return tensors_only(obj, "state dict")
    raise ValueError(f"unknown kind {kind!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--kind", default="auto", choices=["auto", "plain", "ddppo", "cwp"])
    args = ap.parse_args()
    try:
        obj = torch.load(args.input, map_location="cpu")
        tensors = export(obj, args.kind)
    except (OSError, ValueError, KeyError, RuntimeError) as e:
        print(f"export_weights: {args.input}: {e}", file=sys.stderr)
        return 2
    torch.save(tensors, args.output)
    print(f"export_weights: {len(tensors)} tensors -> {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
