// Shared by every kernel. Include after #version and the extensions.
//
// Work-group size comes from specialization constants 0, 1, 2 (set by the host from device
// limits); never hard-code it, never assume a subgroup size.
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z_id = 2) in;

// Large 1D dispatches are folded into 2D by the host (gpu::fold_groups) because
// maxComputeWorkGroupCount[0] can be 65535; this recovers the flat work-group index.
uint flat_workgroup_index() {
  return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
}

// Flat invocation index for 1D kernels (local size y = z = 1).
uint flat_invocation_index() {
  return flat_workgroup_index() * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}
