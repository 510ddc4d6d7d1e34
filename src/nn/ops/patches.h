#pragma once
// Every cell's k x k neighbourhood as channels (im2col, zero padding): what a tuned backbone tail
// reads (head/head_spec.h), so its 3x3 convolution trains as a linear layer on sampled cells.
// Output plane (c k + ky) k + kx holds in[c][y + ky - k/2][x + kx - k/2], a convolution weight's
// [in][ky][kx] order; the output is the top-left out_h x out_w cells (a crop of the input or all
// of it).
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

struct PatchesArgs {
  uint32_t channels = 0, in_h = 0, in_w = 0;
  uint32_t out_h = 0, out_w = 0;  // at most in_h x in_w
  uint32_t kernel = 3;            // odd
  DType dtype = DType::F32;       // of input and output
  gpu::BufferRange input;         // channels x in_h x in_w
  gpu::BufferRange output;        // channels * kernel^2 x out_h x out_w
};

// Error(InvalidArgument) for an empty or even-kernel shape, a crop larger than the input, or
// ranges too small.
void patches(gpu::Stream& s, const PatchesArgs& args);

}  // namespace focustune::nn
