"""Python torch side of bench_train: the same predictor heads (tests/model/make_parity.py),
the same loss and AdamW loop, batch 128 of random cached features. Prints samples/s.
    /usr/bin/python3 tests/bench/train_reference.py
"""
import sys
import time

import torch
import torch.nn.functional as F

sys.path.insert(0, "tests/model")
from make_parity import Predictor  # noqa: E402


def loss_fn(logits, target, occ):
    mse = (logits - target).pow(2).sum() / logits.shape[0] / 120
    return mse + 0.5 * F.binary_cross_entropy_with_logits(logits, occ)


def main():
    torch.set_flush_denormal(True)
    batch, views = 128, 12
    for name, fusion, rgb_dim in (("depth_only", "depth_only", 1), ("smartway", "cross_attention", 384)):
        torch.manual_seed(0)
        p = Predictor(fusion, rgb_dim).train()
        opt = torch.optim.AdamW(p.parameters(), lr=1e-6, weight_decay=0.01)
        rgb, depth = torch.randn(batch * views, rgb_dim), torch.randn(batch * views, 2048)
        target, occ = torch.rand(batch, 120, 12) * 10, (torch.rand(batch, 120, 12) > 0.5).float()
        for threads in (1, 2):
            torch.set_num_threads(threads)
            for i in range(6):
                if i == 1:
                    start = time.perf_counter()
                opt.zero_grad()
                loss_fn(p(rgb, depth), target, occ).backward()
                opt.step()
            rate = 5 * batch / (time.perf_counter() - start)
            print(f"{name:10s} threads={threads}: {rate:8.1f} samples/s", flush=True)


if __name__ == "__main__":
    main()
