#!/usr/bin/python3
"""PyTorch-on-the-CPU timing of a backbone forward pass on one 640x480 frame, the reference the
backbone benchmark (bench/bench_backbone.cpp) compares against in the same run.

  /usr/bin/python3 tools/reference/bench_backbone.py --backbone xfeat --weights xfeat.onnx --iters 10
  /usr/bin/python3 tools/reference/bench_backbone.py --backbone ace --weights random

Prints one line: "<backbone> <mean ms per frame> <iterations>". The gray image is random (the
time does not depend on content); `--weights random` makes ACE-encoder-shaped random weights.
"""
import argparse
import os
import sys
import tempfile
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import backbones  # noqa: E402


def random_ace_weights(path):
    g = torch.Generator().manual_seed(1)
    d = {}
    for name, cin, cout, k, _ in backbones.ACE_ENCODER_LAYERS:
        d[name + ".weight"] = torch.randn(cout, cin, k, k, generator=g) * (2.0 / (cin * k * k)) ** 0.5
        d[name + ".bias"] = torch.zeros(cout)
    torch.save(d, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--backbone", choices=["xfeat", "ace"], default="xfeat")
    ap.add_argument("--weights", required=True)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--iters", type=int, default=10)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    if args.backbone == "ace":
        if args.weights == "random":
            with tempfile.TemporaryDirectory() as d:
                random_ace_weights(d + "/ace.pt")
                net = backbones.AceEncoder(d + "/ace.pt")
        else:
            net = backbones.AceEncoder(args.weights)
    else:
        net = backbones.XFeat(args.weights)
    gray = torch.rand(1, 1, args.height, args.width, generator=torch.Generator().manual_seed(2))
    with torch.no_grad():
        net.features(gray)  # warm-up: allocator and thread pool
        t0 = time.perf_counter()
        for _ in range(args.iters):
            net.features(gray)
        dt = (time.perf_counter() - t0) / args.iters
    print(f"{args.backbone} {dt * 1000:.3f} {args.iters}")


if __name__ == "__main__":
    main()
