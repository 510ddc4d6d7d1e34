#version 450
// Gathers rows by (source row, destination slot) pairs: the training batch's feature rows and
// target triples from one chunk of the training buffer (train::gather_batch, one dispatch each).
// One invocation per (pair, element), neighbouring invocations copying neighbouring elements of
// a row. Rows are copied as stored, bit for bit: 32-bit words, or fp16 values unconverted. Source
// rows past the chunk's capacity are clamped (a bad index never reads outside the binding); pairs
// whose slot is past the destination are skipped (clamping them would race on one slot).
//! variant gather_rows_u32:
//! variant gather_rows_f16: ROWS_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

#ifdef ROWS_FP16
#define ROW_T float16_t
#else
#define ROW_T uint
#endif

layout(std430, binding = 0) readonly buffer Src { ROW_T src[]; };    // rows x width
layout(std430, binding = 1) readonly buffer Pairs { uint pairs[]; };  // (source row, slot)
layout(std430, binding = 2) writeonly buffer Dst { ROW_T dst[]; };   // slots x width
#include "push_constants/gather_rows.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.count * p.width) return;
  const uint pair = i / p.width, e = i - pair * p.width;
  const uint from = min(pairs[p.pairs_first + 2u * pair], p.rows - 1u);
  const uint to = pairs[p.pairs_first + 2u * pair + 1u];
  if (to >= p.slots) return;
  dst[p.dst_first + to * p.width + e] = src[p.src_first + from * p.width + e];
}
