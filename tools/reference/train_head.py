#!/usr/bin/python3
"""Maps a scene in PyTorch on the CPU, written from docs/defaults.md like the C++ code (not from
it, nor from ACE's code): the buffer fill (augmented visits, XFeat descriptors, FocusTune or
uniform cell sampling) and ACE's head training (one-cycle AdamW, dyntanh reprojection loss), then
the head saved as ACE saves it, so `focustune eval --ace-head` evaluates it with our RANSAC.

It is the independent reference for focustune's training: the same budget trained here and by
`focustune map` should reach about the same accuracy, and a schedule that diverges in one
should diverge in the other (tools/bench_trainer.sh runs both on one buffer).

  train_head.py SPLIT SFM_DIR XFEAT.onnx OUT.pt [--height 480 --radius 5 --buffer 200000
      --samples-per-image 1024 --batch 1024 --epochs 20 --head-width 128 --max-lr 0.005
      --sampling focus|uniform --seed 2089 --threads 2 --log LOSS.tsv
      --buffer-prefix DIR/buffer0 --precision fp32|fp16]

--buffer-prefix skips the fill and trains on the buffer `focustune map --debug-dir DIR
--debug-buffer` wrote (DIR/buffer0_*.npy), so the two trainers see the same instances. With
--same-draws the head's initial weights and the epoch shuffles are drawn as focustune draws them
(its counter-based generator, src/common/random.h), so both run the very same iterations and
their per-iteration losses (--log here, training.tsv there) can be compared line by line.

--precision fp16 trains as mixed precision does on a GPU (ACE's default there: autocast with a
gradient scaler), emulated in fp32 arithmetic because the CPU has no fp16 GEMM: every linear
layer's input, weight, bias and output, the residual sums and every gradient flowing back
through them are rounded to fp16 (overflow to inf included), the products accumulate in fp32 as
tensor cores do, the loss and the scale-coordinate division stay fp32, the loss is scaled
dynamically (start 2^16, halved and the step skipped on a non-finite gradient, doubled after
2,000 clean steps) and the master weights and AdamW stay fp32. That tells whether fp16 training
is exact enough for this head before a GPU kernel is written for it.

Prints a JSON line of what it did (iterations, first and final loss, valid share, seconds).
Needs Debian's python3-torch, python3-onnx, python3-numpy, python3-pil (/usr/bin/python3).
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from backbones import XFeat, load_gray  # noqa: E402

MAX_SCALE, MIN_SCALE = 4.0, 0.01
DEPTH_MIN, DEPTH_MAX, HARD_CLAMP, DEPTH_TARGET = 0.1, 1000.0, 1000.0, 10.0


def read_colmap_observations(sfm_dir):
    """Image name -> (camera-from-world R, t, observed 3D points Nx3) from a COLMAP text model."""
    xyz = {}
    with open(os.path.join(sfm_dir, "points3D.txt")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            xyz[int(v[0])] = [float(v[1]), float(v[2]), float(v[3])]
    out = {}
    with open(os.path.join(sfm_dir, "images.txt")) as f:
        lines = [l for l in f if not l.startswith("#")]
    for head, pts in zip(lines[0::2], lines[1::2]):
        v = head.split()
        qw, qx, qy, qz = map(float, v[1:5])
        R = np.array([
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
        ids = [int(i) for i in pts.split()[2::3]]
        P = np.array([xyz[i] for i in ids if i >= 0 and i in xyz]).reshape(-1, 3)
        out[v[9]] = (R, np.array(list(map(float, v[5:8]))), P)
    return out


def read_frames(split):
    """Sorted frames: (name, camera-to-world 4x4, focal length) from an ACE-layout split."""
    frames = []
    for name in sorted(os.listdir(os.path.join(split, "rgb"))):
        key = name.split(".")[0]
        pose = np.loadtxt(os.path.join(split, "poses", key + ".pose.txt")).reshape(4, 4)
        f = float(open(os.path.join(split, "calibration", key + ".calibration.txt")).read().split()[0])
        frames.append((name, pose, f))
    return frames


def augmented_visit(gray, world_to_cam, focal, rng):
    """Scale s ~ U[2/3, 3/2], rotation a ~ U[-15, 15] deg about the centre (reflection padding),
    brightness and contrast +-10%. Returns the image, its camera-from-world 3x4, (fx, fy, cx, cy)
    and the 2x3 map from its pixels back to the unrotated scaled image (for the validity mask)."""
    s = rng.uniform(2 / 3, 3 / 2)
    a = math.radians(rng.uniform(-15, 15))
    h, w = gray.shape[-2:]
    nh, nw = int(round(h * s)), int(round(w * s))
    img = F.interpolate(gray, size=(nh, nw), mode="bilinear", align_corners=False, antialias=s < 1)
    cos, sin = math.cos(a), math.sin(a)
    # Output pixel -> input pixel, relative to the centre: Rot(a). The camera turns the other way.
    theta = torch.tensor([[[cos, -sin * nh / nw, 0.0], [sin * nw / nh, cos, 0.0]]], dtype=torch.float32)
    grid = F.affine_grid(theta, (1, 1, nh, nw), align_corners=False)
    img = F.grid_sample(img, grid, mode="bilinear", padding_mode="reflection", align_corners=False)
    img = img * rng.uniform(0.9, 1.1)
    m = img.mean()
    img = ((img - m) * rng.uniform(0.9, 1.1) + m).clamp(0, 1)
    turn = np.array([[cos, sin, 0.0], [-sin, cos, 0.0], [0.0, 0.0, 1.0]])
    cam = turn @ world_to_cam[:3]
    K = (focal * nw / w, focal * nh / h, nw / 2.0, nh / 2.0)
    back = np.array([[cos, -sin], [sin, cos]])
    return img, cam, K, back


def project(cam, K, X):
    c = X @ cam[:, :3].T + cam[:, 3]
    z = np.maximum(c[:, 2], 1e-9)
    return np.stack([K[0] * c[:, 0] / z + K[2], K[1] * c[:, 1] / z + K[3]], 1), c[:, 2]


def allowed_cells(shape, K, back, cam, points, radius, focus):
    """Cells whose centre came from inside the frame and, for focus sampling, lies within
    `radius` px of an observed SfM point reprojected with the augmented camera."""
    ch, cw = shape
    ys, xs = np.mgrid[0:ch, 0:cw]
    u, v = xs * 8.0 + 4.0 - K[2], ys * 8.0 + 4.0 - K[3]
    su, sv = back[0, 0] * u + back[0, 1] * v + K[2], back[1, 0] * u + back[1, 1] * v + K[3]
    ok = (su >= 0) & (sv >= 0) & (su < 2 * K[2]) & (sv < 2 * K[3])
    if not focus:
        return np.flatnonzero(ok)
    uv, z = project(cam, K, points)
    uv = uv[z > 0]
    near = np.zeros((ch, cw), dtype=bool)
    reach = int(math.ceil(radius / 8.0)) + 1
    base = np.floor((uv - 4.0) / 8.0).astype(np.int64)
    for dx in range(-reach + 1, reach + 1):
        for dy in range(-reach + 1, reach + 1):
            cx, cy = base[:, 0] + dx, base[:, 1] + dy
            d2 = (cx * 8 + 4 - uv[:, 0]) ** 2 + (cy * 8 + 4 - uv[:, 1]) ** 2
            hit = (d2 <= radius * radius) & (cx >= 0) & (cy >= 0) & (cx < cw) & (cy < ch)
            near[cy[hit], cx[hit]] = True
    return np.flatnonzero(near & ok)


def fill_buffer(args, frames, sfm, net, rng):
    C = 64
    features = torch.zeros(args.buffer, C, dtype=torch.float16)
    pixels = np.zeros((args.buffer, 2), dtype=np.float32)
    visit_of = np.zeros(args.buffer, dtype=np.int64)
    cams, Ks = [], []
    filled, visits, empty = 0, 0, 0
    while filled < args.buffer:
        before = filled
        for i in rng.permutation(len(frames)):
            if filled >= args.buffer:
                break
            name, pose, focal = frames[i]
            gray = load_gray(os.path.join(args.split, "rgb", name), height=args.height)
            focal *= args.height / gray_rows(args, name)
            img, cam, K, back = augmented_visit(gray, np.linalg.inv(pose), focal, rng)
            with torch.no_grad():
                desc = net.features(img)
            cells = allowed_cells(desc.shape[1:], K, back, cam, sfm[name][2], args.radius,
                                  args.sampling == "focus")
            visits += 1
            if len(cells) == 0:
                empty += 1
                continue
            pick = rng.choice(cells, args.samples_per_image, replace=len(cells) < args.samples_per_image)
            n = min(len(pick), args.buffer - filled)
            pick = pick[:n]
            features[filled:filled + n] = desc.reshape(C, -1)[:, torch.from_numpy(pick)].T.half()
            pixels[filled:filled + n, 0] = (pick % desc.shape[2]) * 8.0 + 4.0
            pixels[filled:filled + n, 1] = (pick // desc.shape[2]) * 8.0 + 4.0
            visit_of[filled:filled + n] = len(cams)
            cams.append(cam)
            Ks.append(K)
            filled += n
        if filled == before:
            sys.exit(f"{args.split}: no frame has a cell to sample (radius {args.radius} px)")
    return features, pixels, visit_of, np.array(cams), np.array(Ks), visits, empty


def load_buffer(prefix):
    """focustune's buffer (mapping/buffer_npy.h) in fill_buffer's layout."""
    features = torch.from_numpy(np.load(prefix + "_features.npy")).half()
    pixels = np.load(prefix + "_pixels.npy").astype(np.float32)
    visit_of = np.load(prefix + "_visits.npy").astype(np.int64)
    table = np.load(prefix + "_visit_table.npy").astype(np.float64)
    return features, pixels, visit_of, table[:, :12].reshape(-1, 3, 4), table[:, 12:16]


_M64 = (1 << 64) - 1


def splitmix64(x):
    x = (x + 0x9E3779B97F4A7C15) & _M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _M64
    return x ^ (x >> 31)


class CounterRng:
    """focustune's generator: SplitMix64 of a hashed (seed, a, b, c) key and a counter."""

    def __init__(self, seed, a=0, b=0, c=0):
        self.key = splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ a) ^ b) ^ c)
        self.n = 0

    def next(self):
        v = splitmix64(self.key ^ splitmix64(self.n))
        self.n += 1
        return v

    def uniform(self):
        return (self.next() >> 11) * (1.0 / 9007199254740992.0)


def focustune_permutation(n, seed, stream, round_):
    """mapping/permutation.h: Fisher-Yates with counter-based draws."""
    p = list(range(n))
    rng = CounterRng(seed, stream, round_)
    for i in range(n, 1, -1):
        j = rng.next() % i
        p[i - 1], p[j] = p[j], p[i - 1]
    return np.array(p, dtype=np.int64)


def focustune_init(head, seed):
    """head/head_spec.cpp init_head: per layer, weights then biases, U(+-1/sqrt(in)) in double."""
    with torch.no_grad():
        for i, layer in enumerate(head.l.values()):
            rng = CounterRng(seed, 0x4EAD, i)
            bound = 1.0 / math.sqrt(layer.in_features)
            w = [(2 * rng.uniform() - 1) * bound for _ in range(layer.weight.numel())]
            b = [(2 * rng.uniform() - 1) * bound for _ in range(layer.bias.numel())]
            layer.weight.copy_(torch.tensor(w, dtype=torch.float64).reshape(layer.weight.shape))
            layer.bias.copy_(torch.tensor(b, dtype=torch.float64))


SHUFFLE_STREAM = 0x73687566  # mapping/permutation.h kShuffleStream


_rows = {}


def gray_rows(args, name):
    """Rows of the original image (the calibration's focal length is in its pixels)."""
    if name not in _rows:
        from PIL import Image
        _rows[name] = Image.open(os.path.join(args.split, "rgb", name)).size[1]
    return _rows[name]


def ace_layers(C, W):
    """(name, in, out) of ACE's head: skip, res3 (3), one block (3), fc1-3 (homogeneous)."""
    layers = [("head_skip", C, W)] if C != W else []
    layers += [("res3_conv1", C, W), ("res3_conv2", W, W), ("res3_conv3", W, W)]
    layers += [("0c0", W, W), ("0c1", W, W), ("0c2", W, W)]
    return layers + [("fc1", W, W), ("fc2", W, W), ("fc3", W, 4)]


class RoundToHalf(torch.autograd.Function):
    """fp16 storage of a value in both directions: the forward value and the gradient that flows
    back through it are rounded to the nearest fp16 (beyond 65504: inf)."""

    @staticmethod
    def forward(ctx, x):
        return x.half().float()

    @staticmethod
    def backward(ctx, g):
        return g.half().float()


class LossScale:
    """torch's GradScaler, written out so its steps can be counted: the loss is multiplied by
    `scale` (2^16 at first) so that small gradients survive fp16; a step whose gradients overflow
    is skipped and the scale halved, and 2,000 clean steps double it. Disabled (fp32): scale 1,
    every step taken, no gradient scanned."""

    def __init__(self, enabled):
        self.enabled, self.scale, self.clean_steps, self.skipped = enabled, 65536.0 if enabled else 1.0, 0, 0

    def unscale(self, params):
        """Divides the gradients by the scale; False when the step must be skipped."""
        if not self.enabled:
            return True
        grads = [w.grad for w in params]
        if not all(torch.isfinite(g).all() for g in grads):
            self.scale, self.clean_steps, self.skipped = self.scale / 2, 0, self.skipped + 1
            return False
        for g in grads:
            g.div_(self.scale)
        self.clean_steps += 1
        if self.clean_steps == 2000:
            self.scale, self.clean_steps = self.scale * 2, 0
        return True


class Head(torch.nn.Module):
    def __init__(self, C, W, mean, fp16=False):
        super().__init__()
        self.q = RoundToHalf.apply if fp16 else (lambda t: t)
        # nn.Linear's default initialisation is U(+-1/sqrt(fan_in)) for weights and biases.
        self.l = torch.nn.ModuleDict({n: torch.nn.Linear(i, o) for n, i, o in ace_layers(C, W)})
        self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
        self.beta = math.log(2) / (1 - 1 / MAX_SCALE)

    def forward(self, x):
        q = self.q

        def L(name, t):  # fp16 in, fp16 weights, fp32 accumulation, fp16 out (when fp16)
            layer = self.l[name]
            return q(F.linear(q(t), q(layer.weight), q(layer.bias)))

        y = torch.relu(L("res3_conv3", torch.relu(L("res3_conv2", torch.relu(L("res3_conv1", x))))))
        res = q((L("head_skip", x) if "head_skip" in self.l else q(x)) + y)
        res = q(res + torch.relu(L("0c2", torch.relu(L("0c1", torch.relu(L("0c0", res)))))))
        o = L("fc3", torch.relu(L("fc2", torch.relu(L("fc1", res)))))
        h = (F.softplus(o[:, 3:], beta=self.beta) + 1 / MAX_SCALE).clamp(max=1 / MIN_SCALE)
        return o[:, :3] / h + self.mean


def batch_loss(pred, cam, K, target, width):
    """ACE's loss: dyntanh on valid reprojections, L1 to a point 10 m ahead for the others."""
    c = torch.einsum("bij,bj->bi", cam[:, :, :3], pred) + cam[:, :, 3]
    z = c[:, 2].clamp(min=DEPTH_MIN)
    u = torch.stack([K[:, 0] * c[:, 0] / z + K[:, 2], K[:, 1] * c[:, 1] / z + K[:, 3]], 1)
    e = (u - target).abs().sum(1)
    valid = (c[:, 2] >= DEPTH_MIN) & (c[:, 2] <= DEPTH_MAX) & (e <= HARD_CLAMP)
    ahead = torch.stack([(target[:, 0] - K[:, 2]) / K[:, 0], (target[:, 1] - K[:, 3]) / K[:, 1],
                         torch.ones_like(z)], 1) * DEPTH_TARGET
    per = torch.where(valid, width * torch.tanh(e / width), (c - ahead).abs().sum(1))
    return per.sum() / len(pred), valid.float().mean().item()


def save_ace_head(head, path):
    sd = {}
    for n, layer in head.l.items():
        sd[n + ".weight"] = layer.weight.detach().half()[:, :, None, None].clone()
        sd[n + ".bias"] = layer.bias.detach().half().clone()
    sd["mean"] = head.mean.detach().reshape(1, 3, 1, 1).clone()
    sd["max_scale"] = torch.tensor([MAX_SCALE])
    sd["min_scale"] = torch.tensor([MIN_SCALE])
    sd["max_inv_scale"] = torch.tensor([1 / MAX_SCALE])
    sd["min_inv_scale"] = torch.tensor([1 / MIN_SCALE])
    sd["h_beta"] = torch.tensor([head.beta])
    torch.save(sd, path + ".tmp")
    os.replace(path + ".tmp", path)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("split")
    p.add_argument("sfm")
    p.add_argument("xfeat")
    p.add_argument("out")
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--radius", type=float, default=5.0)
    p.add_argument("--buffer", type=int, default=200000)
    p.add_argument("--samples-per-image", type=int, default=1024)
    p.add_argument("--batch", type=int, default=1024)
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--head-width", type=int, default=128)
    p.add_argument("--max-lr", type=float, default=0.005)
    p.add_argument("--sampling", choices=["focus", "uniform"], default="focus")
    p.add_argument("--seed", type=int, default=2089)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--log", help="write iteration, lr, loss, valid share per iteration (TSV)")
    p.add_argument("--buffer-prefix", help="train on focustune's buffer PREFIX_*.npy instead of filling one")
    p.add_argument("--same-draws", action="store_true", help="focustune's initial head and epoch shuffles")
    p.add_argument("--precision", choices=["fp32", "fp16"], default="fp32",
                   help="fp16: mixed-precision training as on a GPU, emulated (see above)")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)

    frames = read_frames(args.split)
    sfm = read_colmap_observations(args.sfm)
    missing = [n for n, _, _ in frames if n not in sfm]
    if missing:
        sys.exit(f"{args.sfm}: no SfM image for {len(missing)} frames, e.g. {missing[0]}")
    net = XFeat(args.xfeat)

    t0 = time.time()
    if args.buffer_prefix:
        features, pixels, visit_of, cams, Ks = load_buffer(args.buffer_prefix)
        args.buffer, visits, empty = len(features), len(cams), 0
    else:
        features, pixels, visit_of, cams, Ks, visits, empty = fill_buffer(args, frames, sfm, net, rng)
    fill_s = time.time() - t0

    mean = np.mean([pose[:3, 3] for _, pose, _ in frames], axis=0)
    head = Head(features.shape[1], args.head_width, mean, fp16=args.precision == "fp16")
    if args.same_draws:
        focustune_init(head, args.seed)
    steps_per_epoch = max(1, args.buffer // args.batch)
    total = args.epochs * steps_per_epoch
    opt = torch.optim.AdamW(head.parameters(), lr=args.max_lr, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.01)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.max_lr, total_steps=total, pct_start=0.3,
                                                div_factor=25, final_div_factor=1e4, cycle_momentum=False)
    cams_t, Ks_t = torch.from_numpy(cams).float(), torch.from_numpy(Ks).float()
    pixels_t, visit_t = torch.from_numpy(pixels), torch.from_numpy(visit_of)
    log = open(args.log, "w") if args.log else None
    losses, first, valid_share = [], None, 0.0
    loss_scale = LossScale(enabled=args.precision == "fp16")
    t0 = time.time()
    it = 0
    for epoch in range(args.epochs):
        if args.same_draws:
            order = torch.from_numpy(focustune_permutation(args.buffer, args.seed, SHUFFLE_STREAM, epoch))
        else:
            order = torch.from_numpy(rng.permutation(args.buffer))
        for b in range(steps_per_epoch):
            idx = order[b * args.batch:(b + 1) * args.batch]
            v = visit_t[idx]
            s = 1 - math.sqrt(1 - (it / total) ** 2)
            width = (1 - s) * 50 + 1
            lr = opt.param_groups[0]["lr"]
            loss, valid_share = batch_loss(head(features[idx].float()), cams_t[v], Ks_t[v], pixels_t[idx], width)
            opt.zero_grad()
            (loss * loss_scale.scale).backward()
            if loss_scale.unscale(head.parameters()):
                opt.step()
            sched.step()  # also after a skipped step, as with torch's GradScaler
            value = loss.item()
            first = value if first is None else first
            losses.append(value)
            if log:
                log.write(f"{it}\t{lr:.6g}\t{value:.6g}\t{valid_share:.4f}\n")
            it += 1
    train_s = time.time() - t0
    final = float(np.mean(losses[-10:]))
    save_ace_head(head, args.out)
    print(json.dumps({"iterations": it, "visits": visits, "visits_without_cells": empty,
                      "first_loss": first, "final_loss": final, "max_loss": max(losses),
                      "valid_fraction": valid_share, "precision": args.precision,
                      "skipped_steps": loss_scale.skipped, "final_loss_scale": loss_scale.scale,
                      "diverged": not math.isfinite(final) or final > 10 * first,
                      "fill_seconds": round(fill_s, 1), "train_seconds": round(train_s, 1)}))


if __name__ == "__main__":
    main()
