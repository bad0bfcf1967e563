#!/usr/bin/env python3
"""Turn a Python checkpoint into the plain {name: tensor} dict SmartWay C++ loads
(torch.save({k: v}) -> torch::pickle_load), keeping the original parameter names.

  /usr/bin/python3 scripts/export_weights.py IN.pth OUT.pt [--kind auto|plain|ddppo|cwp] [--trust-pickle]

Recognised layouts (--kind auto picks one):
  plain   a state dict: torchvision resnet50, DINOv2 hub weights, or a SmartWay checkpoint
  ddppo   habitat DD-PPO checkpoints ({'state_dict': ..., 'config': ...}, e.g.
          gibson-2plus-resnet50.pth): keeps actor_critic.net.visual_encoder.* only
  cwp     WZ / DC waypoint checkpoints ({'predictor': {'state_dict': ...}})
A 'module.' prefix (DataParallel) is removed. Exit code 2 for an unrecognised file.

IN.pth is loaded with torch.load(weights_only=True): tensors, numbers, strings and containers
only, so a hostile file cannot run code. A checkpoint that pickles other Python objects (habitat's
DD-PPO checkpoints carry their yacs config) is refused with a message; --trust-pickle loads it
with full unpickling, which runs whatever code the file names: only for files from a source you
trust.
"""
import argparse
import pickle
import sys

import torch

ENCODER_PREFIX = "actor_critic.net.visual_encoder."


class _SetitemsPickler(pickle._Pickler):
    """Writes every dict as MARK ... SETITEMS. Python's pickler writes a one-entry dict with
    SETITEM, which LibTorch 1.13's C++ unpickler (torch::pickle_load) does not know ("Unknown
    opcode for unpickling at 0x73"): a single-tensor export would be unreadable."""

    def _batch_setitems(self, items):
        items = list(items)
        if not items:
            return
        self.write(pickle.MARK)
        for k, v in items:
            self.save(k)
            self.save(v)
        self.write(pickle.SETITEMS)


class _PickleModule:
    Pickler = _SetitemsPickler
    Unpickler = pickle.Unpickler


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
    ap.add_argument("--trust-pickle", action="store_true",
                    help="load with full unpickling (runs code the file names; trusted files only)")
    args = ap.parse_args()
    try:
        try:
            obj = torch.load(args.input, map_location="cpu", weights_only=not args.trust_pickle)
        except pickle.UnpicklingError as e:
            print(f"export_weights: {args.input} holds Python objects besides tensors, so the safe loader "
                  f"(weights_only=True) refused it: {str(e).splitlines()[-1][:200]}\n"
                  "  If you trust where the file came from, re-run with --trust-pickle "
                  "(full unpickling can run code the file names).", file=sys.stderr)
            return 2
        tensors = export(obj, args.kind)
    except (OSError, ValueError, KeyError, RuntimeError) as e:
        print(f"export_weights: {args.input}: {e}", file=sys.stderr)
        return 2
    torch.save(tensors, args.output, pickle_module=_PickleModule)
    print(f"export_weights: {len(tensors)} tensors -> {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
