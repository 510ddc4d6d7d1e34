#version 450
// Decoded RGBA8 image -> grayscale float image of another size, through an affine warp (resize,
// in-plane rotation), with a tent filter (bilinear at radius 1, antialiased when shrinking),
// reflection at the borders, a validity mask (1 where the output pixel maps inside the source
// frame), brightness/contrast jitter and an affine normalisation (g - offset) * scale.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint rgba[]; };
layout(std430, binding = 1) writeonly buffer Gray { float gray[]; };
layout(std430, binding = 2) writeonly buffer Mask { float mask[]; };
layout(push_constant) uniform Push {
  uint src_w, src_h, out_w, out_h;
  float a00, a01, a10, a11, b0, b1;  // source = A * output + b (continuous pixel coordinates)
  float radius;
  float brightness, contrast, pivot;
  float out_offset, out_scale;
  uint luma;  // 0: mean of R, G, B (XFeat); 1: ITU-R 601 luma (PIL's convert("L"), ACE)
} p;

float gray_at(int x, int y) {
  const uint v = rgba[uint(y) * p.src_w + uint(x)];
  const vec3 c = vec3(float(v & 0xffu), float((v >> 8) & 0xffu), float((v >> 16) & 0xffu)) * (1.0 / 255.0);
  return p.luma != 0u ? dot(c, vec3(0.299, 0.587, 0.114)) : (c.r + c.g + c.b) * (1.0 / 3.0);
}

// numpy's "reflect": mirror about the edge pixel without repeating it (d c b | a b c d | c b a).
int reflect_index(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i = abs(i) % period;
  return i >= n ? period - i : i;
}

void main() {
  const uint ox = gl_GlobalInvocationID.x, oy = gl_GlobalInvocationID.y;
  if (ox >= p.out_w || oy >= p.out_h) return;
  const vec2 o = vec2(float(ox) + 0.5, float(oy) + 0.5);
  const vec2 s = vec2(p.a00 * o.x + p.a01 * o.y + p.b0, p.a10 * o.x + p.a11 * o.y + p.b1);
  const bool inside = s.x >= 0.0 && s.y >= 0.0 && s.x <= float(p.src_w) && s.y <= float(p.src_h);
  const vec2 u = s - 0.5;  // in pixel-index space
  const int x0 = int(ceil(u.x - p.radius)), x1 = int(floor(u.x + p.radius));
  const int y0 = int(ceil(u.y - p.radius)), y1 = int(floor(u.y + p.radius));
  float sum = 0.0, wsum = 0.0;
  for (int y = y0; y <= y1; ++y) {
    const float wy = max(0.0, 1.0 - abs(float(y) - u.y) / p.radius);
    if (wy == 0.0) continue;
    const int ry = reflect_index(y, int(p.src_h));
    for (int x = x0; x <= x1; ++x) {
      const float w = wy * max(0.0, 1.0 - abs(float(x) - u.x) / p.radius);
      if (w == 0.0) continue;
      sum += w * gray_at(reflect_index(x, int(p.src_w)), ry);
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
