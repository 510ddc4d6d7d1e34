#version 450
// FocusTune's focus mask, step 1 of 2: every SfM seed point is projected with the augmented
// camera (camera-from-world [R|t], intrinsics of the warped image); points behind the camera or
// outside the frame are dropped; every feature cell whose centre (8x + 4, 8y + 4) lies within
// `radius` px of a projected point gets hit[cell] |= 1. Scattering per point costs
// O(points * (radius / 8)^2) instead of O(points * cells) for a per-cell loop. The result is a
// union, so the atomics make it independent of invocation order. The host fills hit with 0
// first; focus_mask_valid.comp then combines it with the augmentation's validity mask.
// `precise` keeps the compiler from fusing multiply-adds, so the CPU reference
// (cpu_reference/focus_mask.cpp) sees the same rounding up to division (see the test's tolerance).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Points { float points[]; };  // xyz per point
layout(std430, binding = 1) readonly buffer Indices { uint indices[]; };  // seed -> point
layout(std430, binding = 2) buffer Hit { uint hit[]; };
#include "push_constants/focus_mask.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.seeds) return;
  const uint point = p.use_indices != 0u ? indices[p.index_first + i] : i;
  const float X = points[3u * point], Y = points[3u * point + 1u], Z = points[3u * point + 2u];
  precise const float cz = p.r20 * X + p.r21 * Y + p.r22 * Z + p.t2;
  if (!(cz > 0.0)) return;  // behind the camera (or NaN)
  precise const float cxw = p.r00 * X + p.r01 * Y + p.r02 * Z + p.t0;
  precise const float cyw = p.r10 * X + p.r11 * Y + p.r12 * Z + p.t1;
  precise const float u = p.fx * (cxw / cz) + p.cx;
  precise const float v = p.fy * (cyw / cz) + p.cy;
  if (!(u >= 0.0 && u < float(p.width) && v >= 0.0 && v < float(p.height))) return;
  // Candidate cells, one wider on each side than the exact bound so that rounding here can never
  // drop a cell; the distance test below decides. Clamped as floats: the radius may be huge.
  const float last_x = float(p.cells_x - 1u), last_y = float(p.cells_y - 1u);
  const uint x0 = uint(clamp(floor((u - p.radius - 4.0) / 8.0) - 1.0, 0.0, last_x));
  const uint x1 = uint(clamp(ceil((u + p.radius - 4.0) / 8.0) + 1.0, 0.0, last_x));
  const uint y0 = uint(clamp(floor((v - p.radius - 4.0) / 8.0) - 1.0, 0.0, last_y));
  const uint y1 = uint(clamp(ceil((v + p.radius - 4.0) / 8.0) + 1.0, 0.0, last_y));
  for (uint y = y0; y <= y1; ++y) {
    precise const float dy = float(8u * y + 4u) - v;
    for (uint x = x0; x <= x1; ++x) {
      precise const float dx = float(8u * x + 4u) - u;
      precise const float d2 = dx * dx + dy * dy;
      if (d2 <= p.radius2) atomicOr(hit[p.hit_first + y * p.cells_x + x], 1u);
    }
  }
}
