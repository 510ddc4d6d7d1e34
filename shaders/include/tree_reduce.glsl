// Work-group tree reductions in shared memory for 1D work groups of any size (not only powers of
// two), with no assumption about the subgroup size. Every invocation of the group must call them
// (they contain barriers): callers keep inactive invocations alive with neutral values instead
// of returning early. Include after common.glsl.

// Largest power of two strictly below the work-group size (0 for a group of one): the first fold
// distance, so that fold pairs (i, i + s) with i + s < size cover everything.
uint tree_first_stride() {
  uint s = 1u;
  while (s < gl_WorkGroupSize.x) s <<= 1u;
  return s >> 1u;
}
