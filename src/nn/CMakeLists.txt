# The GPU ops: each kernel's host side (tensors, GEMM, convolution, the image warp, ...).
focustune_layer(nn DEPENDS common gpu image PUSH_CONSTANTS)
