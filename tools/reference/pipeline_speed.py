#!/usr/bin/python3
"""focustune's pipeline in PyTorch on the CPU, timed stage by stage, for tools/bench_speed.sh.

  pipeline_speed.py XFEAT.onnx SPLIT SFM_DIR FRAMES THREADS

Written from docs/ like the C++ code, not from it: per mapping visit, the image decoded and
resized to 480 rows times a random scale in [2/3, 3/2], rotated by up to 15 degrees (reflection
padding), brightness and contrast jitter, XFeat's descriptors, the FocusTune mask (the frame's
observed SfM points reprojected with the augmented camera, cells within 5 px, inside the frame)
and 1024 cells sampled into an fp16 buffer (train_head.py's fill, timed per visit); one
ACE head training step (batch 5120, width 512: forward, loss, backward, AdamW); one query
(decode, 480 rows, XFeat, the 512-wide head on every cell). RANSAC is not part of it: PyTorch has
none (ACE calls a C++ extension). Prints `name milliseconds` lines.
"""
import math
import os
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from backbones import XFeat, load_gray  # noqa: E402
from train_head import allowed_cells, augmented_visit, read_colmap_observations  # noqa: E402


def fill(net, split, sfm, frames, rng, buffer):
    names = sorted(os.listdir(os.path.join(split, "rgb")))[:frames]
    filled = 0
    t0 = time.time()
    for name in names:
        key = name.split(".")[0]
        f = float(open(os.path.join(split, "calibration", key + ".calibration.txt")).read().split()[0])
        gray = load_gray(os.path.join(split, "rgb", name), height=480)
        f *= 480.0 / Image.open(os.path.join(split, "rgb", name)).size[1]
        R, t, P = sfm[name]
        img, cam, K, back = augmented_visit(gray, np.hstack([R, t[:, None]]), f, rng)
        desc = net.features(img)  # 64 x h x w
        cells = allowed_cells(desc.shape[1:], K, back, cam, P, 5.0, True)
        if len(cells) == 0:
            continue
        pick = rng.choice(cells, 1024, replace=len(cells) < 1024)
        flat = desc.reshape(desc.shape[0], -1)[:, torch.from_numpy(pick)].T.half()
        n = min(1024, buffer.shape[0] - filled)
        buffer[filled:filled + n] = flat[:n]
        filled += n
    return (time.time() - t0) * 1000.0 / len(names)


def head_layers(C, W):
    torch.manual_seed(0)
    lin = torch.nn.Linear
    return [lin(C, W)] + [lin(C if k == 0 else W, W) for k in range(3)] + [lin(W, W) for _ in range(5)] + [lin(W, 4)]


def head_forward(layers, x):
    skip, r = layers[0](x), x
    for l in layers[1:4]:
        r = torch.relu(l(r))
    res = skip + r
    y = res
    for l in layers[4:7]:
        y = torch.relu(l(y))
    res = res + y
    y = res
    for l in layers[7:9]:
        y = torch.relu(l(y))
    o = layers[9](y)
    beta = math.log(2) / (1 - 1 / 4)
    h = torch.clamp(F.softplus(o[:, 3:], beta=beta) + 0.25, max=100.0)
    return o[:, :3] / h


def training_step_ms(C=64, W=512, B=5120, iters=3):
    layers = head_layers(C, W)
    params = [p for l in layers for p in l.parameters()]
    opt = torch.optim.AdamW(params, lr=2e-4, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.01)
    x = torch.rand(B, C).half()
    target = torch.rand(B, 2) * 480
    R, t = torch.eye(3), torch.tensor([0.0, 0.0, 2.0])
    K = torch.tensor([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
    w = 50.0

    def step():
        c = head_forward(layers, x.float()) @ R.T + t
        p = c @ K.T
        e = (p[:, :2] / torch.clamp(p[:, 2:], min=0.1) - target).abs().sum(1)
        valid = (c[:, 2] >= 0.1) & (c[:, 2] <= 1000) & (e <= 1000)
        tc = 10 * torch.cat([target, torch.ones(B, 1)], 1) @ torch.linalg.inv(K).T
        loss = torch.where(valid, w * torch.tanh(e / w), (c - tc).abs().sum(1)).sum() / B
        opt.zero_grad()
        loss.backward()
        opt.step()

    step()
    t0 = time.time()
    for _ in range(iters):
        step()
    return (time.time() - t0) * 1000.0 / iters


def query_ms(net, image, C=64, W=512, repeats=3):
    layers = head_layers(C, W)
    best = None
    for _ in range(repeats + 1):
        t0 = time.time()
        gray = load_gray(image, height=480)
        with torch.no_grad():
            t1 = time.time()
            desc = net.features(gray)
            t2 = time.time()
            head_forward(layers, desc.reshape(C, -1).T)
            t3 = time.time()
        times = ((t1 - t0) * 1000.0, (t2 - t1) * 1000.0, (t3 - t2) * 1000.0)
        best = times if best is None or sum(times) < sum(best) else best
    return best


def main():
    onnx_path, split, sfm_dir, frames, threads = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
    torch.set_num_threads(threads)
    net = XFeat(onnx_path)
    sfm = read_colmap_observations(sfm_dir)
    rng = np.random.default_rng(2089)
    buffer = torch.zeros(frames * 1024, 64, dtype=torch.float16)
    with torch.no_grad():
        fill(net, split, sfm, 2, rng, buffer)  # warm-up: oneDNN picks its kernels
        print("fill_ms_per_image %.3f" % fill(net, split, sfm, frames, rng, buffer))
    print("step_ms %.3f" % training_step_ms())
    image = os.path.join(split, "rgb", sorted(os.listdir(os.path.join(split, "rgb")))[0])
    load, backbone, head = query_ms(net, image)
    print("query_load_ms %.3f" % load)
    print("query_backbone_ms %.3f" % backbone)
    print("query_head_ms %.3f" % head)


if __name__ == "__main__":
    main()
