#!/usr/bin/python3
"""Reference descriptors for one image with PyTorch on the CPU, written as .npy (C x H x W, float32).

  /usr/bin/python3 tools/reference/features.py IMAGE OUT.npy --backbone xfeat --weights xfeat.onnx

Compare against `focustune features IMAGE --out OURS.npy` with tools/reference/compare_npy.py.
"""
import argparse
import sys
import time

import numpy as np
import torch

sys.path.insert(0, __file__.rsplit("/", 1)[0])
import backbones  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("image")
    ap.add_argument("out")
    ap.add_argument("--backbone", choices=["xfeat", "ace"], default="xfeat")
    ap.add_argument("--weights", required=True)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    net = backbones.XFeat(args.weights) if args.backbone == "xfeat" else backbones.AceEncoder(args.weights)
    gray = backbones.load_gray(args.image, args.height, luma=args.backbone == "ace")
    with torch.no_grad():
        t0 = time.perf_counter()
        f = net.features(gray)
        dt = time.perf_counter() - t0
    np.save(args.out, f.numpy().astype(np.float32))
    print(f"{args.backbone} features {tuple(f.shape)} in {dt * 1000:.1f} ms -> {args.out}")


if __name__ == "__main__":
    main()
