#version 450
// Decoded RGBA8 image -> grayscale float image of another size, through an affine warp (resize,
// in-plane rotation), with a tent filter (bilinear at radius 1, antialiased when shrinking),
// reflection padding where the warp looks outside the source, a validity mask (1 where the output pixel maps inside the source
// frame), brightness/contrast jitter and an affine normalisation (g - offset) * scale.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint rgba[]; };
layout(std430, binding = 1) writeonly buffer Gray { float gray[]; };
layout(std430, binding = 2) writeonly buffer Mask { float mask[]; };
#include "push_constants/image_warp.h"

float gray_at(int x, int y) {
  const uint v = rgba[uint(y) * p.src_w + uint(x)];
  const vec3 c = vec3(float(v & 0xffu), float((v >> 8) & 0xffu), float((v >> 16) & 0xffu)) * (1.0 / 255.0);
  return p.luma != 0u ? dot(c, vec3(0.299, 0.587, 0.114)) : (c.r + c.g + c.b) * (1.0 / 3.0);
}

// numpy's "reflect" (d c b | a b c d | c b a) on a continuous pixel-index coordinate: the sample
// position is mirrored about the centres of the edge pixels. The filter then drops the taps that
// fall outside the image and renormalises, as PIL and PyTorch's antialiased resize do, so an
// unrotated resize matches theirs at the borders too.
float reflect_coord(float u, int n) {
  if (n == 1) return 0.0;
  const float period = float(2 * (n - 1));
  u = mod(abs(u), period);
  return u > float(n - 1) ? period - u : u;
}

void main() {
  const uint ox = gl_GlobalInvocationID.x, oy = gl_GlobalInvocationID.y;
  if (ox >= p.out_w || oy >= p.out_h) return;
  const vec2 o = vec2(float(ox) + 0.5, float(oy) + 0.5);
  const vec2 s = vec2(p.a00 * o.x + p.a01 * o.y + p.b0, p.a10 * o.x + p.a11 * o.y + p.b1);
  const bool inside = s.x >= 0.0 && s.y >= 0.0 && s.x <= float(p.src_w) && s.y <= float(p.src_h);
  const vec2 u = vec2(reflect_coord(s.x - 0.5, int(p.src_w)), reflect_coord(s.y - 0.5, int(p.src_h)));
  const int x0 = max(int(ceil(u.x - p.radius)), 0), x1 = min(int(floor(u.x + p.radius)), int(p.src_w) - 1);
  const int y0 = max(int(ceil(u.y - p.radius)), 0), y1 = min(int(floor(u.y + p.radius)), int(p.src_h) - 1);
  float sum = 0.0, wsum = 0.0;
  for (int y = y0; y <= y1; ++y) {
    const float wy = max(0.0, 1.0 - abs(float(y) - u.y) / p.radius);
    if (wy == 0.0) continue;
    for (int x = x0; x <= x1; ++x) {
      const float w = wy * max(0.0, 1.0 - abs(float(x) - u.x) / p.radius);
      if (w == 0.0) continue;
      sum += w * gray_at(x, y);
      wsum += w;
    }
  }
  float g = wsum > 0.0 ? sum / wsum : 0.0;
  g = clamp(g * p.brightness, 0.0, 1.0);
  g = clamp((g - p.pivot) * p.contrast + p.pivot, 0.0, 1.0);
  const uint i = oy * p.out_w + ox;
  gray[i] = (g - p.out_offset) * p.out_scale;
  mask[i] = inside ? 1.0 : 0.0;
}
