"""PyTorch reference implementations of focustune's backbones, for tests and benchmarks.

Independent of focustune's C++ code: the weights are read with the `onnx` package (XFeat) or
`torch.load` (ACE encoder), the layers are plain torch.nn.functional calls following docs/backbones.md
section 3. Needs Debian's python3-torch, python3-onnx and python3-numpy (/usr/bin/python3).
"""
import math

import numpy as np
import torch
import torch.nn.functional as F


def load_xfeat_convs(onnx_path):
    """The conv layers of the XFeat descriptor path, in graph order, as (weight, bias, stride, pad)."""
    import onnx
    from onnx import numpy_helper

    model = onnx.load(onnx_path)
    inits = {i.name: numpy_helper.to_array(i) for i in model.graph.initializer}
    convs = []
    for node in model.graph.node:
        if node.op_type != "Conv":
            continue
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        w = torch.from_numpy(inits[node.input[1]].copy())
        b = torch.from_numpy(inits[node.input[2]].copy())
        convs.append((w, b, attrs["strides"][0], attrs["pads"][0]))
    # Descriptor path: block1 (4), skip1 (1), block2 (2), block3 (3), block4 (3), block5 (4),
    # fusion (3): 20 convs; the keypoint and heatmap heads follow and are not needed.
    return convs[:20]


class XFeat:
    def __init__(self, onnx_path):
        self.convs = load_xfeat_convs(onnx_path)

    def _conv(self, x, i, relu=True):
        w, b, stride, pad = self.convs[i]
        y = F.conv2d(x, w, b, stride=stride, padding=pad)
        return F.relu(y) if relu else y

    def features(self, gray):
        """gray: 1x1xHxW in [0, 1] -> 64 x ceil(H/8) x ceil(W/8) descriptors (not L2-normalised)."""
        h, w = gray.shape[-2:]
        x = F.instance_norm(gray, eps=1e-5)
        ph, pw = (32 - h % 32) % 32, (32 - w % 32) % 32
        x = F.pad(x, (0, pw, 0, ph), mode="replicate")
        b1 = self._conv(self._conv(self._conv(self._conv(x, 0), 1), 2), 3)
        skip = self._conv(F.avg_pool2d(x, 4, 4), 4, relu=False)
        x2 = self._conv(self._conv(b1 + skip, 5), 6)
        x3 = self._conv(self._conv(self._conv(x2, 7), 8), 9)
        x4 = self._conv(self._conv(self._conv(x3, 10), 11), 12)
        x5 = self._conv(self._conv(self._conv(self._conv(x4, 13), 14), 15), 16)
        size = x3.shape[-2:]
        up4 = F.interpolate(x4, size=size, mode="bilinear", align_corners=False)
        up5 = F.interpolate(x5, size=size, mode="bilinear", align_corners=False)
        f = self._conv(self._conv(x3 + up4 + up5, 17), 18)
        f = self._conv(f, 19, relu=False)
        return f[0, :, : math.ceil(h / 8), : math.ceil(w / 8)]


ACE_ENCODER_LAYERS = [  # name, cin, cout, kernel, stride
    ("conv1", 1, 32, 3, 1), ("conv2", 32, 64, 3, 2), ("conv3", 64, 128, 3, 2), ("conv4", 128, 256, 3, 2),
    ("res1_conv1", 256, 256, 3, 1), ("res1_conv2", 256, 256, 1, 1), ("res1_conv3", 256, 256, 3, 1),
    ("res2_conv1", 256, 512, 3, 1), ("res2_conv2", 512, 512, 1, 1), ("res2_conv3", 512, 512, 3, 1),
    ("res2_skip", 256, 512, 1, 1),
]


class AceEncoder:
    def __init__(self, pt_path):
        sd = torch.load(pt_path, map_location="cpu")
        self.p = {k: v.float() for k, v in sd.items()}

    def _conv(self, x, name, stride=1, relu=True):
        w = self.p[name + ".weight"]
        y = F.conv2d(x, w, self.p[name + ".bias"], stride=stride, padding=w.shape[-1] // 2)
        return F.relu(y) if relu else y

    def features(self, gray):
        """gray: 1x1xHxW in [0, 1] -> 512 x H/8 x W/8 (ceil for odd sizes, as the convs pad)."""
        x = (gray - 0.4) / 0.25
        x = self._conv(x, "conv1")
        x = self._conv(x, "conv2", 2)
        x = self._conv(x, "conv3", 2)
        r = self._conv(x, "conv4", 2)
        x = self._conv(self._conv(self._conv(r, "res1_conv1"), "res1_conv2"), "res1_conv3")
        r = r + x
        x = self._conv(self._conv(self._conv(r, "res2_conv1"), "res2_conv2"), "res2_conv3")
        return (self._conv(r, "res2_skip", relu=False) + x)[0]


def load_gray(path, height=480, luma=False):
    """Image file -> 1x1xHxW gray in [0, 1], resized to `height` (bilinear, antialiased)."""
    from PIL import Image

    img = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0
    gray = img @ np.array([0.299, 0.587, 0.114]) if luma else img.mean(axis=2)
    t = torch.from_numpy(gray.astype(np.float32))[None, None]
    if t.shape[-2] != height:
        width = int(t.shape[-1] * height / t.shape[-2])
        t = F.interpolate(t, size=(height, width), mode="bilinear", align_corners=False, antialias=True)
    return t
