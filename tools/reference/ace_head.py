#!/usr/bin/python3
"""PyTorch reference of ACE's scene-coordinate head (docs/defaults.md#head), written from the paper's
description, for tests: runs a head file on descriptors and prints scene coordinates.

  ace_head.py HEAD.pt DESCRIPTORS.txt BATCH OUT.txt

DESCRIPTORS.txt: BATCH x C floats (one per line, instance-major); OUT.txt: BATCH x 3 values.
Computed in float64 from the stored (fp16) weights.
"""
import sys

import torch
import torch.nn.functional as F


def forward(sd, x):
    def conv(name, t, relu=True):
        w = sd[name + ".weight"].double().flatten(1)
        y = t @ w.T + sd[name + ".bias"].double()
        return F.relu(y) if relu else y

    res = x
    y = conv("res3_conv3", conv("res3_conv2", conv("res3_conv1", res)))
    res = (conv("head_skip", res, relu=False) if "head_skip.weight" in sd else res) + y
    b = 0
    while f"{b}c0.weight" in sd:
        res = res + conv(f"{b}c2", conv(f"{b}c1", conv(f"{b}c0", res)))
        b += 1
    o = conv("fc3", conv("fc2", conv("fc1", res)), relu=False)
    if o.shape[1] == 4:
        beta = float(sd["h_beta"])
        h = F.softplus(o[:, 3:4], beta=beta) + float(sd["max_inv_scale"])
        h = h.clamp(max=float(sd["min_inv_scale"]))
        o = o[:, :3] / h
    return o + sd["mean"].double().flatten()


def main():
    head, descriptors, batch, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    sd = torch.load(head, map_location="cpu")
    with open(descriptors) as f:
        values = [float(v) for v in f.read().split()]
    x = torch.tensor(values, dtype=torch.float64).reshape(batch, -1)
    with torch.no_grad():
        y = forward(sd, x)
    with open(out, "w") as f:
        for v in y.flatten().tolist():
            f.write("%.17g\n" % v)


if __name__ == "__main__":
    main()
