#version 450
// ACE's training loss for one instance per invocation (docs/defaults.md#loss), fused with the
// head's dehomogenisation so the backward pass starts from d loss / d raw output:
//   h = min(softplus(o3; beta) + 1 / max_scale, 1 / min_scale);  x = o[0:3] / h + mean
//   c = R x + t;  p = K c, p_z clamped to >= depth_min;  e = |p_xy / p_z - target|_1
//   valid (depth_min <= c_z <= depth_max, e <= max_error):  w tanh(e / w)
//   invalid:  |c - depth_target K^-1 [target, 1]|_1
// Outputs, in one binding (4 storage buffers in all: what every device allows): d_raw, d (batch
// loss) / d raw, i.e. already divided by the batch size; the scene coordinates; stats, the
// instance's loss at i and 1 when valid, else 0, at batch + i (summed afterwards for the stats).
// The formulas and branch conditions follow src/cpu_reference/reprojection_loss.cpp and
// src/head/dehomogenise.cpp line by line, so the two agree up to fp32 rounding.
//! variant head_loss:
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Raw { float raw[]; };          // batch x outs
layout(std430, binding = 1) readonly buffer Targets { uint targets[]; };   // batch x (x, y fp32 bits, visit)
layout(std430, binding = 2) readonly buffer Table { float table[]; };      // rows of 16 floats
layout(std430, binding = 3) writeonly buffer Out { float out_[]; };        // d_raw, scene, stats
#include "push_constants/head_loss.h"

float sgn(float v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.batch) return;
  const uint outs = p.homogeneous != 0u ? 4u : 3u;
  const vec3 o = vec3(raw[i * outs], raw[i * outs + 1u], raw[i * outs + 2u]);
  const vec3 mean = vec3(p.mean_x, p.mean_y, p.mean_z);

  // Dehomogenise; dx_do3[r] = d x_r / d o3 (0 where h is clamped or the head is not homogeneous).
  float inv_h = 1.0;
  vec3 dx_do3 = vec3(0.0);
  if (p.homogeneous != 0u) {
    // No clamp on z: softplus is linear, not saturated, for large z (clamping z at 80 capped h at
    // 86.8, below the 1/min_scale = 100 clamp, and made trained heads diverge). Each branch takes
    // exp of a non-positive argument, so both are finite for every z.
    const float z = p.beta * raw[i * 4u + 3u];
    const float softplus = (z > 0.0 ? z + log(1.0 + exp(-z)) : log(1.0 + exp(z))) / p.beta;
    float h = softplus + p.inv_max_scale;
    const bool clamped = h > p.inv_min_scale;
    if (clamped) h = p.inv_min_scale;
    // The sigmoid's exp is clamped: it is 0 or 1 in fp32 long before |z| = 80.
    const float dh = clamped ? 0.0 : 1.0 / (1.0 + exp(-clamp(z, -80.0, 80.0)));
    inv_h = 1.0 / h;
    dx_do3 = -o * (inv_h * inv_h) * dh;
  }
  const vec3 x = o * inv_h + mean;

  const uint ti = p.targets_first + 3u * i;
  const uint row = p.table_first + 16u * min(targets[ti + 2u], p.visit_count - 1u);
  // R rows and t from the row-major 3x4 camera-from-world.
  const vec3 r0 = vec3(table[row], table[row + 1u], table[row + 2u]);
  const vec3 r1 = vec3(table[row + 4u], table[row + 5u], table[row + 6u]);
  const vec3 r2 = vec3(table[row + 8u], table[row + 9u], table[row + 10u]);
  const vec3 t = vec3(table[row + 3u], table[row + 7u], table[row + 11u]);
  const float fx = table[row + 12u], fy = table[row + 13u], cx = table[row + 14u], cy = table[row + 15u];
  const vec2 target = vec2(uintBitsToFloat(targets[ti]), uintBitsToFloat(targets[ti + 1u]));

  const vec3 c = vec3(dot(r0, x), dot(r1, x), dot(r2, x)) + t;
  const vec3 pc = vec3(fx * c.x + cx * c.z, fy * c.y + cy * c.z, c.z);
  const bool z_clamped = pc.z < p.depth_min;
  const float pz = z_clamped ? p.depth_min : pc.z;
  const vec2 d = pc.xy / pz - target;
  const float e = abs(d.x) + abs(d.y);
  const bool valid = c.z >= p.depth_min && c.z <= p.depth_max && e <= p.max_error;

  float loss;
  vec3 dc;  // d loss / d c (camera coordinates)
  if (valid) {
    // tanh saturates in fp32 long before 15; clamping keeps exp() inside tanh finite.
    const float th = tanh(min(e / p.width, 15.0));
    loss = p.width * th;
    const float de = 1.0 - th * th;
    const float sx = sgn(d.x), sy = sgn(d.y);
    const vec3 dp = vec3(sx / pz, sy / pz, z_clamped ? 0.0 : -(sx * pc.x + sy * pc.y) / (pz * pz));
    dc = de * vec3(fx * dp.x, fy * dp.y, cx * dp.x + cy * dp.y + dp.z);  // K^T dp
  } else {
    const vec3 target_c = p.depth_target * vec3((target.x - cx) / fx, (target.y - cy) / fy, 1.0);
    const vec3 diff = c - target_c;
    loss = abs(diff.x) + abs(diff.y) + abs(diff.z);
    dc = vec3(sgn(diff.x), sgn(diff.y), sgn(diff.z));
  }
  const vec3 dx = (dc.x * r0 + dc.y * r1 + dc.z * r2) * p.inv_batch;  // R^T dc, per batch

  const uint dr = p.d_raw_first + i * outs, sc = p.scene_first + 3u * i;
  out_[dr] = dx.x * inv_h;
  out_[dr + 1u] = dx.y * inv_h;
  out_[dr + 2u] = dx.z * inv_h;
  if (p.homogeneous != 0u) out_[dr + 3u] = dot(dx, dx_do3);
  out_[sc] = x.x;
  out_[sc + 1u] = x.y;
  out_[sc + 2u] = x.z;
  out_[p.stats_first + i] = loss;
  out_[p.stats_first + p.batch + i] = valid ? 1.0 : 0.0;
}
